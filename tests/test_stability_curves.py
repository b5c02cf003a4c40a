"""The stable workspace of a cross-section (issue 20, item 6): stability curves, where an IK
branch's stiffness K becomes singular, and the regions where a branch is stable.

MARIONET-CRANE as the paper gives it is stable at every IK solution of Fig. 4 (right)'s box
(both solutions at the pose of section III.A.2 proved stable; no det K = 0 in the box). The
curves are checked on a top-heavy MARIONET-CRANE (its centre of mass 0.4 m above the platform
frame, 0.43-0.47 m above the attachments: the platform behaves as an inverted pendulum where
the cables are slack enough), whose branch + loses stability at z_g = 2 across a curve near
x_g = 0.654, y_g = 10 (found by a grid of IK searches with the stability verdict):

* every traced point is an IK solution (residual of the IK system at its pose, scaled, below
  1e-9: Newton's tolerance on the curve system) with det K = 0: the smallest eigenvalue of the
  scaled stiffness is below 1e-6 of the largest (the points solve the Moore-Spence system of
  J_FK to ~1e-10; K's condition number amplifies that by ~1e3 at most here);
* on the two sides of the curve (1 mm off, along its normal) the index differs by one (proved
  on the certified IK solutions there);
* the JSON has the "stability" kind and the regions; the shading agrees with independent IK
  searches and stability verdicts at grid points away from the curve.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import sagedu.model.robots as robots
from sagedu.analyses import (
    cross_section,
    ik_stability,
    stability_across,
    stable_cross_section,
    stable_regions,
    trace_stability_curves,
)
from sagedu.model import scaled_stiffness, stiffness
from sagedu.model._stiffness import rotation_length
from sagedu.paper import MARIONET_POSE
from sagedu.systems import ik_system

#: a box of the z = 2 plane where the top-heavy robot's branch + crosses det K = 0
BOX = (0.55, 0.75, 9.9, 10.1)


def top_heavy():
    return robots.marionet_crane().replace(center_of_mass=[0, 0, 0.4])


@pytest.fixture(scope="module")
def section():
    sec = cross_section(top_heavy(), "z=2", BOX, scan=1)
    trace_stability_curves(sec)
    sec.stability = stable_regions(sec, (30, 30))
    return sec


def _curves(section):
    return [c for c in section.curves if c.kind == "stability"]


def test_points_have_det_K_zero_and_solve_the_IK(section):
    curves = _curves(section)
    assert len(curves) == 1
    c = curves[0]
    robot = c.system.aug.robot
    length = rotation_length(robot)
    for k in np.linspace(0, len(c.w) - 1, 9).round().astype(int):
        st = c.state(int(k))
        K = stiffness(robot, st["L0"], st["pose"], st["Fx"], st["Fz"], st["alpha"])
        Ks = scaled_stiffness(K, length)
        ev = np.linalg.eigvalsh((Ks + Ks.T) / 2)
        assert abs(ev[0]) < 1e-6 * ev[-1]
        ik = ik_system(robot, list(st["pose"]))
        u = ik.pack(q=ik.q, L0=st["L0"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
        assert np.max(np.abs(ik.residual(u) / ik.equation_scale)) < 1e-9
    # the certified sample: a Kantorovich ball round each holds a true point of the curve
    assert c.certificates and all(ct.certified for ct in c.certificates.values())


def test_index_differs_by_one_across_the_curve(section):
    c = _curves(section)[0]
    for k in np.linspace(5, len(c.w) - 6, 5).round().astype(int):
        plus, minus = stability_across(c, int(k), offset=1e-3)
        assert {plus.index, minus.index} == {0, 1}
        assert plus.stable != minus.stable
        assert plus.evidence == minus.evidence == "proved"  # on certified IK solutions
    piece = next(p for p in section.pieces if p["curve"] == section.curves.index(c))
    assert sorted(piece["indices"]) == [0, 1] and piece["branch"] == "+"


def test_json_has_stability_curves_and_regions(section):
    d = json.loads(json.dumps(section.to_dict()))
    stab = [e for e in d["curves"] if e["kind"] == "stability"]
    assert stab and all(e["branch"] == "+" and sorted(e["indices"]) == [0, 1]
                        and e["indices_evidence"] == "proved" for e in stab)
    assert d["stability"]["curves"] == 1 and d["stability"]["evidence"] == "numerical"
    verdicts = {(r["branch"], r["verdict"]) for r in d["stability"]["regions"]}
    assert verdicts == {("+", "stable"), ("+", "unstable")}
    assert all(r["sample_evidence"] == "proved" for r in d["stability"]["regions"])
    traced = [t for t in d["traced"] if t["kind"] == "stability"]
    assert traced and not any(e["kind"] == "det_J_FK_sign" for e in traced[0]["events"])


def test_shading_agrees_with_stability_at_grid_points(section):
    """Independent IK searches (another seed) and their proved verdicts at points of the grid
    at least 1 cm from the curve: each solution of branch + is stable exactly where the
    shading says so."""
    regions = section.stability
    c = _curves(section)[0]
    checked = 0
    for a in (0.56, 0.62, 0.69, 0.74):
        for b in (9.92, 10.08):
            if np.min(np.hypot(c.points[:, 0] - a, c.points[:, 1] - b)) < 0.01:
                continue
            for e in ik_stability(section.robot, section.plane, (a, b), seed=3):
                assert e["stability"].evidence == "proved"
                want = "stable" if e["stability"].stable else "unstable"
                assert regions.verdict_at(e["branch"], (a, b)) == want
                checked += 1
    assert checked >= 6


def test_marionet_pose_both_solutions_stable():
    """Section III.A.2's pose (Fig. 4 right's star): its two IK solutions, one per branch,
    are both stable, proved (arb L D L^T on the certified solutions)."""
    out = ik_stability(robots.marionet_crane(), "z=2", MARIONET_POSE[:2])
    assert [e["branch"] for e in out] == ["+", "-"]
    for e in out:
        s = e["stability"]
        assert s.stable is True and s.index == 0 and s.evidence == "proved"
        assert s.eigenvalues[0] > 100.0  # the smallest scaled eigenvalue, ~238 N/m


def test_fig4_right_box_is_stable_everywhere():
    """Fig. 4 (right): no det K = 0 in the box, every region stable at its sample."""
    from sagedu.paper import MARIONET_SECTION_BOX

    sec = stable_cross_section(robots.marionet_crane(), "z=2", MARIONET_SECTION_BOX,
                               reference=MARIONET_POSE[:2], scan=1, grid=(30, 30))
    assert not _curves(sec)
    assert sec.stability.regions
    assert all(r["verdict"] == "stable" for r in sec.stability.regions if r["size"] >= 2)
    assert sec.stability.verdict_at("+", MARIONET_POSE[:2]) == "stable"
    assert sec.stability.verdict_at("-", MARIONET_POSE[:2]) == "stable"


def test_cli_workspace_reports_the_stability_curve(tmp_path, capsys):
    from pathlib import Path

    from sagedu.cli._cli import main

    data = Path(robots.__file__).parents[1] / "data" / "marionet-crane.toml"
    src = data.read_text().replace("center_of_mass = [0.0, 0.0, 0.0]",
                                   "center_of_mass = [0.0, 0.0, 0.4]")
    assert "0.4]" in src
    path = tmp_path / "top-heavy.toml"
    path.write_text(src)
    assert main(["workspace", str(path), "--box", *map(str, BOX), "--scan", "1", "-q"]) == 0
    out = capsys.readouterr().out
    assert "stability (det K = 0)" in out
    assert ("index 0 on one side and 1 on the other" in out
            or "index 1 on one side and 0 on the other" in out)
    assert "stable workspace: 1 stability curve(s)" in out
    assert "unstable (index 1)" in out and "stable (index 0)" in out


def test_kinematics_explorer_draws_unstable_solutions_apart():
    """Notebook 02's widget: the top-heavy robot's branch + is unstable left of the curve
    (x_g = 0.62) and stable right of it (x_g = 0.70): the readout says so with the evidence,
    the cables are drawn faint dash-dotted, then solid."""
    import re

    from sagedu.presentation.widgets import kinematics_explorer

    e = kinematics_explorer(top_heavy(), [0.62, 10.0, 2.0], span=0.1, step=0.01, dpi=20)
    plus = [t for t in e.tracked if t.stability is not None and t.stability.index == 1]
    assert plus, [t.stability for t in e.tracked]
    k = e.tracked.index(plus[0])

    def readout():
        return " ".join(re.sub(r"<[^>]+>", " ", e.readout.value).split())

    assert "unstable (index 1)" in readout() and "proved" in readout()
    assert e.artists[k].cables.get_linestyle() == "-."
    e.x.value = 0.70
    t = e.tracked[k]
    assert t.ok and t.stability.stable is True and t.stability.evidence == "proved"
    assert e.artists[k].cables.get_linestyle() == "-"


def test_interrupt_keeps_the_stability_curves(monkeypatch):
    """Ctrl-C while the regions are classified: the section comes back with its curves."""
    import sagedu.analyses._stability_curves as sc
    from sagedu.errors import Interrupted

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sc, "stable_regions", interrupted)
    with pytest.raises(Interrupted) as info:
        sc.stable_cross_section(top_heavy(), "z=2", (0.6, 0.7, 9.95, 10.05), scan=1,
                                certify_count=0, classify_count=0)
    part = info.value.partial
    assert part.partial and part.stability is None
    assert [c.kind for c in part.curves] == ["stability"]
