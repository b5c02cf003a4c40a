"""The ``sagedu`` command line: ``robot list``, ``robot show``, errors and help."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import sagedu
from sagedu.cli import main
from sagedu.model.robots import PRESETS


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------------------------ robot list / show


def test_robot_list_names_every_preset(capsys):
    code, out, err = run(capsys, "robot", "list")
    assert code == 0 and err == ""
    lines = out.splitlines()
    assert [line.split()[0] for line in lines] == list(PRESETS)
    assert "6 cables" in lines[0] and "8 cables" in lines[1]


@pytest.mark.parametrize("name", list(PRESETS))
def test_robot_show_table_is_describe(capsys, name):
    code, out, err = run(capsys, "robot", "show", name)
    assert code == 0 and err == ""
    assert out == sagedu.model.robots.load(name).describe() + "\n"


def test_robot_show_accepts_underscores_and_case(capsys):
    code, out, _ = run(capsys, "robot", "show", "Marionet_Crane")
    assert code == 0
    assert out.startswith("robot marionet-crane: 6 cables")


def test_robot_show_json_is_to_dict(capsys):
    code, out, err = run(capsys, "robot", "show", "cogiro", "--json")
    assert code == 0 and err == ""
    assert json.loads(out) == sagedu.model.robots.cogiro().to_dict()


def test_robot_show_toml_round_trips(capsys, tmp_path):
    code, out, _ = run(capsys, "robot", "show", "marionet-crane", "--toml")
    assert code == 0
    tomllib.loads(out)  # valid TOML
    path = tmp_path / "crane.toml"
    path.write_text(out)
    again = sagedu.model.robots.load(path)
    ref = sagedu.model.robots.marionet_crane()
    np.testing.assert_array_equal(again.A, ref.A)
    np.testing.assert_array_equal(again.B, ref.B)
    np.testing.assert_array_equal(again.EA, ref.EA)
    assert again.mass == ref.mass and again.max_length == ref.max_length
    # and the file is shown like the preset it copies
    code, out2, _ = run(capsys, "robot", "show", str(path))
    assert code == 0 and out2 == ref.describe() + "\n"


def test_robot_show_json_file(capsys, tmp_path):
    path = tmp_path / "six.json"
    path.write_text(json.dumps(sagedu.model.robots.symmetric_six().to_dict()))
    code, out, err = run(capsys, "robot", "show", str(path))
    assert code == 0 and err == ""
    assert out.startswith("robot symmetric-six: 6 cables")


def test_json_and_toml_are_exclusive(capsys):
    code, out, err = run(capsys, "robot", "show", "cogiro", "--json", "--toml")
    assert code == 2 and out == ""
    assert "not allowed with" in err


# ------------------------------------------------------------------ bad input


def test_unknown_preset_exits_2_naming_it(capsys):
    code, out, err = run(capsys, "robot", "show", "no-such-robot")
    assert code == 2 and out == ""
    assert err.startswith("sagedu: error: ")
    assert "'no-such-robot'" in err
    assert "marionet-crane" in err  # and says what exists
    assert err.count("\n") == 1  # one line, no traceback


def test_missing_file_exits_2(capsys, tmp_path):
    path = tmp_path / "absent.toml"
    code, out, err = run(capsys, "robot", "show", str(path))
    assert code == 2 and out == ""
    assert err.startswith("sagedu: error: ") and str(path) in err


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("name = [unclosed", "not a valid robot file"),
        ('name = "x"\n[platform]\nmass = 1.0\n', "[[cables]]"),
        ('name = "x"\ncolour = "red"\n', "unknown key"),
        ('[platform]\nmass = -1.0\n[cable]\nEA = 1.0\nmu = 1.0\n'
         '[[cables]]\nA = [0.0, 0.0, 5.0]\nB = [0.0, 0.0, 0.0]\n', "mass"),
    ],
    ids=["syntax", "no-cables", "unknown-key", "negative-mass"],
)
def test_invalid_file_exits_2(capsys, tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code, out, err = run(capsys, "robot", "show", str(path))
    assert code == 2 and out == ""
    assert err.startswith("sagedu: error: ")
    assert str(path) in err and fragment in err


def test_invalid_json_file_exits_2(capsys, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    code, _, err = run(capsys, "robot", "show", str(path))
    assert code == 2 and "not a valid robot file" in err


def test_unknown_command_is_a_usage_error(capsys):
    code, out, err = run(capsys, "fly")
    assert code == 2 and out == ""
    assert "invalid choice" in err


@pytest.mark.parametrize("argv", [[], ["robot"]])
def test_missing_command_prints_usage(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith("usage: sagedu") and "a command is required" in err


# ------------------------------------------------------------------ help


@pytest.mark.parametrize("argv", [[], ["robot"], ["robot", "list"], ["robot", "show"]])
def test_help_everywhere(capsys, argv):
    code, out, err = run(capsys, *argv, "--help")
    assert code == 0 and err == ""
    assert out.startswith("usage: sagedu")


def test_show_help_describes_the_formats(capsys):
    _, out, _ = run(capsys, "robot", "show", "--help")
    assert "PRESET|FILE" in out and "--json" in out and "--toml" in out


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"sagedu {sagedu.__version__}"


def test_installed_entry_point_help():
    exe = Path(sys.executable).with_name("sagedu")
    cmd = str(exe) if exe.exists() else shutil.which("sagedu")
    assert cmd, "the sagedu console script is not installed (pip install -e .)"
    proc = subprocess.run([cmd, "--help"], capture_output=True, text=True, timeout=60,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: sagedu")
    assert "robot" in proc.stdout
