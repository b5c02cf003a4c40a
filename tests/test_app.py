"""sagedu app: the Voilà command it builds and its checks (no server started here)."""

from __future__ import annotations

import pytest

import sagedu.cli._cli as cli
import sagedu.presentation._app as app
from sagedu.errors import InvalidInputError


def test_voila_listens_on_localhost_only():
    cmd = app.voila_command("notebooks", port=9123, python="py")
    assert cmd[:4] == ["py", "-m", "voila", "notebooks"]
    assert "--Voila.ip=127.0.0.1" in cmd and "--port=9123" in cmd and "--no-browser" in cmd
    assert any(a.startswith("--MappingKernelManager.cull_idle_timeout=") for a in cmd)
    # extra options come last, so that they override the defaults
    assert app.voila_command("nb", extra_args=["--x=1"])[-1] == "--x=1"


def test_find_notebook_by_number_name_or_path():
    root = app.notebooks_dir()
    nb = app.find_notebook("03", root)
    assert nb.name == "03_singularity_types.ipynb"
    assert app.find_notebook("03_singularity_types", root) == nb
    assert app.find_notebook(str(nb), root) == nb
    with pytest.raises(InvalidInputError, match="no notebook matches '99'"):
        app.find_notebook("99", root)
    with pytest.raises(InvalidInputError, match="more than one"):
        app.find_notebook("0", root)


def test_cli_reports_a_bad_notebook_or_port(capsys):
    assert cli.main(["app", "99", "--no-browser"]) == 2
    assert "no notebook matches" in capsys.readouterr().err
    assert cli.main(["app", "--port", "70000", "--no-browser"]) == 2
    assert "port 70000" in capsys.readouterr().err


def test_url_of_a_notebook_and_of_the_list(tmp_path):
    assert app.app_url(8866, None) == "http://127.0.0.1:8866/"
    assert app.app_url(8866, tmp_path / "01_x.ipynb").endswith("/voila/render/01_x.ipynb")
