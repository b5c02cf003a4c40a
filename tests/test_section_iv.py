"""Section IV.A presented: the paper's Tables III and IV as data, this computation's tables
beside them, Fig. 5 and 6, the rows of ``sagedu reproduce --only IV`` and notebook 06's app.

The fast tests use the short form of the experiment (:func:`sagedu.paper._paper.cogiro_fk_study`,
``short=True``: the FK branch from COGIRO's IK pose through two folds, some ten seconds); the
whole experiment (minutes) runs in the slow test of ``reproduce``.
"""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

import sagedu.paper._paper as paper
from sagedu.analyses._branch_ends import end_diagnostics
from sagedu.model._kinematics import jacobian
from sagedu.model._layout import IK_LAYOUT

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def study():
    return paper.cogiro_fk_study(short=True, cache=False)


# ------------------------------------------------------------------ the paper's data


def test_paper_tables_are_consistent_with_the_papers_text():
    """The transcription of Tables III and IV against what the paper's text says of them:
    50 solutions, no entry for 9 and 12 (stopped at L0^1 < 0.1, the 2 stops), and the 7 pairs
    ending at the same pose have identical entries in both tables (a typo in one of the two
    copies would show here)."""
    assert sorted(paper.PAPER_TABLE_IV) == list(range(1, 51))
    stops = [k for k, v in paper.PAPER_TABLE_IV.items() if v is None]
    assert stops == [9, 12] and len(stops) == paper.PAPER_IV_COUNTS["stops_below_range"]
    assert sorted(paper.PAPER_TABLE_III) == [k for k in range(1, 51) if k not in (9, 12)]
    assert len(paper.PAPER_IV_PAIRS) == paper.PAPER_IV_COUNTS["pairs"]
    for i, j in paper.PAPER_IV_PAIRS:
        assert paper.PAPER_TABLE_III[i] == paper.PAPER_TABLE_III[j], (i, j)
        assert paper.PAPER_TABLE_IV[i] == paper.PAPER_TABLE_IV[j], (i, j)
    # the paper: |J_FK| at its folds between 1e-105 and 1e-87, J regular
    dets = [abs(v[1]) for v in paper.PAPER_TABLE_IV.values() if v]
    assert 1e-106 < min(dets) and max(dets) < 1e-86
    assert all(v[2] > 0 for v in paper.PAPER_TABLE_IV.values() if v)


# ------------------------------------------------------------------ tables and figures


def test_tables_are_the_ends_diagnostics_and_sit_beside_the_papers(study):
    t3, t4 = paper.table_III(study), paper.table_IV(study)
    assert [r["branch"] for r in t3] == [e.index + 1 for e in study.ends]
    e = study.ends[0]
    assert t3[0]["cond_J_IK"] == e.diagnostics.cond_J_IK
    assert t3[0]["max_Fx"] == float(np.max(np.asarray(e.fold.state["Fx"], dtype=float)))
    assert t4[0]["L0_1"] == e.fold.value_string and t4[0]["det_J"] == e.diagnostics.det_J
    text = paper.format_tables_III_IV(study)
    # the paper's first row of each table, and one line of orders of magnitude per column
    assert "1.51e+07" in text and "5.73e+06" in text and "1.5e-103" in text
    assert text.count("orders of magnitude") == 4
    assert "paper 1e2 .. 1e7" in text  # cond J_IK: 451 to 9.09e7 in Table III


def test_cond_J_IK_along_the_branch_is_an_independent_svd_and_grows_to_the_fold(study):
    """Fig. 6's data: the condition number at a branch point is that of J_IK computed here
    from the kinematics (numpy SVD); it grows by orders of magnitude towards the fold and
    ends at the fold's value."""
    k = paper.figure_5_branch(study)
    L0_1, cond = paper.cond_J_IK_along(study, k)
    e = study.ends[k]
    b = e.branch
    st = b.state(3)
    J = jacobian(study.robot, IK_LAYOUT, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"])
    sv = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    assert math.isclose(cond[3], sv[0] / sv[-1], rel_tol=1e-9)
    assert L0_1[-1] == float(e.fold.value) and cond[-1] == e.diagnostics.cond_J_IK
    assert np.all(np.diff(L0_1[:-1]) < 0)  # decreasing L0^1, as the paper's experiment
    assert cond[-1] > 100 * cond[0]


def test_taut_and_sagging_follow_their_definition(study):
    st = study.ends[0].fold.state
    taut, sag = paper.taut_and_sagging(study.robot, st)
    Fx = np.asarray(st["Fx"], dtype=float)
    wL0 = np.asarray(study.robot.mu) * study.robot.g * np.asarray(st["L0"], dtype=float)
    assert set(taut) == set(np.flatnonzero(Fx / wL0 >= 100)) and taut
    assert set(sag) == set(np.flatnonzero(Fx < wL0)) and sag
    # the sagging cables' forces are many decades below the taut ones' (paper Fig. 5)
    assert Fx[taut].min() > 1e3 * Fx[sag].max()


def test_figures_5_and_6_draw_the_fold(study, tmp_path):
    from sagedu.paper.figures import figure_5, figure_6

    k = paper.figure_5_branch(study)
    f5 = figure_5(study, k, tmp_path / "f5.png")
    f6 = figure_6(study, k, tmp_path / "f6.png")
    assert (tmp_path / "f5.png").stat().st_size > 1000 and (tmp_path / "f6.png").exists()
    side = f5.axes[1]
    # the side view: 8 cables and 8 chords, the platform, the anchors (and the legend's 2)
    assert len(side.lines) == 2 * study.robot.n + 2 + 2
    x, y = f6.axes[0].lines[0].get_data()
    assert len(x) == len(paper.cond_J_IK_along(study, k)[0]) and f6.axes[0].get_yscale() == "log"


def test_end_diagnostics_at_the_fold_agree_with_a_direct_evaluation(study):
    """The tables' J: ``sqrt(det(J J^T))`` at the fold, from the diagnostics at the fold's
    working precision and from a float64 evaluation at the fold's state."""
    e = study.ends[0]
    d = end_diagnostics(study.robot, {k: np.asarray(v, dtype=float)
                                      for k, v in e.fold.state.items()})
    assert math.isclose(d.det_J, e.diagnostics.det_J, rel_tol=1e-8)


# ------------------------------------------------------------------ notebook 06's app


def test_explorer_moves_every_branch_and_shows_the_merge(study):
    from sagedu.presentation.widgets import cogiro_fold_explorer

    e = cogiro_fold_explorer(study, dpi=20)
    fold = float(study.ends[0].fold.value)
    e.L0_1.value = round(fold + 0.3, 3)
    assert e.status == "2 solutions"
    (p0, s0), (p1, s1) = e.current
    gap_far = np.linalg.norm(np.subtract(s0["pose"][:3], s1["pose"][:3]))
    e.L0_1.value = round(fold, 3)
    assert e.status == "fold of branch 1" and "merge" in e.readout.value
    (_, s0), (_, s1) = e.current
    gap_fold = np.linalg.norm(np.subtract(s0["pose"][:3], s1["pose"][:3]))
    assert gap_fold < 0.1 * gap_far
    e.L0_1.value = round(fold - 0.05, 3)
    assert e.status == "0 solutions" and e.current == []
    # interpolated states are close to solutions: Newton from them converges at once
    from sagedu.solvers._newton import newton

    e.L0_1.value = round(fold + 0.3, 3)
    p, st = e.current[0]
    system = p.system.with_values(L0_1=float(e.L0_1.value))
    u0 = system.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
    r = newton(system, u0)
    assert r.converged and r.iterations <= 6
    assert np.abs(system.state(r.u)["pose"][:3] - st["pose"][:3]).max() < 1e-2
    # the fold list puts the slider at the fold and goes back to its prompt
    k = e.folds[0][0]
    e.to_fold.value = k
    assert e.status == f"fold of branch {k + 1}" and e.to_fold.value == -1


# ------------------------------------------------------------------ reproduce (slow)


@pytest.mark.slow
def test_reproduce_section_IV_rows_and_tables():
    from sagedu.paper._reproduce import PAPER, reproduce

    tables: dict = {}
    rows = reproduce("IV", tables=tables)
    ids = [r.id for r in rows]
    for rid in ("IV.A.fk_solutions", "IV.A.stops_below_0.1", "IV.A.pairs", "IV.A.non_parallel",
                "IV.A.partners_found", "IV.A.combined"):
        assert rid in ids and PAPER[rid] is not None
    by = {r.id: r for r in rows}
    assert by["IV.A.non_parallel"].computed >= by["IV.A.partners_found"].computed >= 0
    assert "not the paper's data" in by["IV.A.pairs"].note
    assert len(tables["IV.A"]["table_III"]) == by["IV.A.fk_solutions"].computed
    # issue 20: the index at every fold changes by one, the jump lands on a named, stable,
    # proved solution; the stability table has one row per branch
    assert by["IV.A.index_at_folds"].agrees and by["IV.A.jump"].agrees
    assert by["IV.A.stable_fk_preset"].computed >= 1 and by["IV.A.jump"].evidence == "numerical"
    st = tables["IV.A.stability"]
    assert len(st["branches"]) == by["IV.A.fk_solutions"].computed
    assert st["jump"]["landing_evidence"] == "proved" and "the jump at" in st["text"]
