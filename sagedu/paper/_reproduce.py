"""Every number of the paper that sagedu reproduces, computed from scratch.

:func:`reproduce` returns rows ``(id, quantity, paper, computed, agrees, note)``; the ids are
stable (the CLI's ``sagedu reproduce --json`` prints them):

============================  ===============================================================
``III.A.1.rank_J``            symmetric 6-cable robot at its symmetric pose: rank of J (paper 3)
``III.A.1.rank_J_IK``         ... rank of J_IK (paper 15 of 18)
``III.A.2.ik_solutions``      MARIONET-CRANE at (1.196, 11.83, 2), R = I: IK solutions with
                              L0 <= 25 m (paper 2)
``III.A.2.fold_x``            x_g of the fold where those two branches meet (paper
                              1.1989510436242703461)
``III.A.2.fold_det_J``        |J| at the fold (paper 0.08538)
``III.A.2.fold_min_Fx``       lowest Fx at the fold (paper 1.1115666)
``III.A.2.fold_type``         singularity type at the fold (paper: full IK singularity)
``IV.A.L0_1``                 COGIRO: L0 of cable 1 from the IK at (1, 0, 2) (paper 10.48214993)
``IV.A.fk_solutions``         COGIRO: FK solutions at those lengths (paper 50)
``IV.A.stops_below_0.1``      branches along decreasing L0^1 that reach L0^1 < 0.1 (paper 2)
``IV.A.pairs``                pairs of starting branches ending at the same fold (paper 7)
``IV.A.non_parallel``         other folds, J regular: not parallel-robot singularities (paper 34)
``IV.A.partners_found``       of those, how many have their partner branch shown (paper 34)
``IV.A.combined``             folds where J_IK is singular too: combined singularities (paper 0)
``IV.A.stable_fk_preset``     COGIRO: stable FK solutions at those lengths (not in the paper:
                              issue 20; the study's model, the suspended one in the note)
``IV.A.stable_fk_min_norm``   ... at the minimum-norm tensions' lengths
``IV.A.index_at_folds``       folds where the index of K changes by exactly one (saddle-nodes)
``IV.A.jump``                 the FK solution the platform lands on past the reference branch's
                              fold (steepest descent of the energy)
============================  ===============================================================

The rows the paper has no number for (issue 20's stability) have ``paper`` None (printed
``-``).

Section IV.A also has the analogues of the paper's Tables III and IV, printed beside the
paper's values: :func:`sagedu.paper.format_tables_III_IV` (``sagedu reproduce --only IV``
prints them after the rows), and the stability table (:func:`sagedu.paper.
format_stability_IV`: the index of every branch at its start, its end and both sides of each
fold, the stable FK solutions at both sets of lengths, the jump).

How close a number must be, and why, is in each row's note. The cable and mass data of
MARIONET-CRANE are not in the paper (see its robot file); those of COGIRO are assumptions, so
section IV's numbers are reported, not expected to agree.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import mpmath
import numpy as np

import sagedu.model.robots as robots
from sagedu.analyses._classify import classify
from sagedu.errors import InvalidInputError, NoSolutionError
from sagedu.evidence import (
    NUMERICAL,
    PROVED,
    PROVED_AT_POINT,
    SEARCHED,
    Evidence,
    check,
    describe,
    weakest,
)
from sagedu.paper._paper import (
    COGIRO_L0,
    PAPER_TABLE_III,
    PAPER_TABLE_IV,
    cogiro_fk_singularities,
    cogiro_lengths,
    first_fold,
    format_tables_III_IV,
    marionet_branches,
    symmetric_solution,
    table_III,
    table_IV,
)

__all__ = ["Row", "reproduce", "format_table", "SECTIONS", "PAPER"]

#: The paper's numbers, as printed.
PAPER = {
    "III.A.1.rank_J": 3,
    "III.A.1.rank_J_IK": 15,
    "III.A.2.ik_solutions": 2,
    "III.A.2.fold_x": "1.1989510436242703461",
    "III.A.2.fold_det_J": 0.08538,
    "III.A.2.fold_min_Fx": 1.1115666,
    "III.A.2.fold_type": "full IK",
    "IV.A.L0_1": 10.48214993,
    "IV.A.fk_solutions": 50,
    "IV.A.stops_below_0.1": 2,
    "IV.A.pairs": 7,
    "IV.A.non_parallel": 34,
    "IV.A.partners_found": 34,
    "IV.A.combined": 0,
    # issue 20: the paper does not discuss stability
    "IV.A.stable_fk_preset": None,
    "IV.A.stable_fk_min_norm": None,
    "IV.A.index_at_folds": None,
    "IV.A.jump": None,
}
SECTIONS = ("III.A.1", "III.A.2", "IV.A")


@dataclass(frozen=True)
class Row:
    """One number of the paper and sagedu's value of it.

    Attributes
    ----------
    id : str
        Stable identifier (module docstring), e.g. ``"III.A.2.fold_x"``.
    quantity : str
        What the number is.
    paper : object
        The paper's value, as printed (:data:`PAPER`).
    computed : object
        sagedu's value (None if it could not be computed).
    agrees : bool
        Whether it agrees to the tolerance stated in ``note``.
    note : str
        How it was computed, and why that tolerance.
    evidence : str
        What the computed value rests on (:mod:`sagedu.evidence`), the weakest of its parts:
        ``"proved"`` (a certified enclosure of the true object), ``"proved_at_point"`` (a
        proof at a computed point only, e.g. the ranks at the symmetric pose of III.A.1, which
        cannot be certified), ``"numerical"`` (a value evaluated in floating point) or
        ``"searched"`` (a count: what a search found within its budget, no proof that nothing
        is missing). Default ``"numerical"``: a row never claims more than it is given.

    Examples
    --------
    >>> row = Row("III.A.1.rank_J", "rank J", 3, 3, True, "scaled, tolerance 1e-10")
    >>> row.to_dict()["computed"], row.agrees, row.evidence
    (3, True, 'numerical')
    """

    id: str
    quantity: str
    paper: object
    computed: object
    agrees: bool
    note: str
    evidence: Evidence = NUMERICAL

    def __post_init__(self) -> None:
        check(self.evidence)

    def to_dict(self) -> dict:
        """The row as a JSON-ready dict (the CLI's ``reproduce --json``).

        Returns
        -------
        dict
            Keys ``id``, ``quantity``, ``paper``, ``computed``, ``agrees``, ``note``,
            ``evidence``.

        Examples
        --------
        >>> list(Row("IV.A.L0_1", "L0_1", 10.48, 10.49, False, "").to_dict())
        ['id', 'quantity', 'paper', 'computed', 'agrees', 'note', 'evidence']
        """
        return asdict(self)


# ------------------------------------------------------------------ evidence of a row


def _label(obj, fallback: Evidence) -> Evidence:
    """The label a result object states (its ``evidence``), else ``fallback``."""
    own = getattr(obj, "evidence", None)
    return fallback if own is None else check(own)


def _classification_label(c) -> Evidence:
    """A classification's label; without one, what ``confirmed`` guarantees: every rank
    proved at least at the enclosure's centre (proved at a point), else numerical."""
    if c is None:
        return NUMERICAL
    return _label(c, PROVED_AT_POINT if c.confirmed else NUMERICAL)


def _fold_label(f, typed: bool = False) -> Evidence:
    """A located fold's label (its location: proved when certified by Kantorovich); with
    ``typed``, also its type's (the classification's), the weaker of the two."""
    where = _label(f, PROVED if f.certified else NUMERICAL)
    if not typed:
        return where
    return weakest(where, _classification_label(f.classification))


# ------------------------------------------------------------------ III.A.1


def _rows_III_A_1(dps: int = 40) -> list[Row]:
    """Section III.A.1: the ranks at the symmetric pose."""
    rob = robots.symmetric_six()
    # the data exact and the solution at the working precision: the symmetry (the rank
    # deficiency) holds to dps digits, not to float64's
    pose, L0, Fx, Fz = symmetric_solution(rob, dps=dps)
    with mpmath.workdps(dps):
        c = classify(rob, pose, L0, Fx, Fz)
    note = (f"symmetric_six() defaults (dimensions not in the paper), solved at {dps} digits "
            f"from the exact data; numerical ranks of the scaled matrices at relative "
            f"tolerance {c.tol:g}; proved (ball arithmetic): {_proofs_text(c)}; numerical: "
            f"{'; '.join(m for m in c.notes if m.startswith('rank')) or 'nothing'}; "
            f"type: {c.type}")
    # the symmetric pose's solution is not isolated: it cannot be certified, so whatever is
    # proved there is proved at the computed point, not about the true solution
    ev = weakest(PROVED_AT_POINT, _classification_label(c))
    return [
        Row("III.A.1.rank_J", "rank J at the symmetric pose", PAPER["III.A.1.rank_J"],
            c.rank_J, c.rank_J == 3, note, ev),
        Row("III.A.1.rank_J_IK", "rank J_IK (18 x 18) at the symmetric pose",
            PAPER["III.A.1.rank_J_IK"], c.rank_J_IK, c.rank_J_IK == 15, note, ev),
    ]


def _proofs_text(c) -> str:
    return "; ".join(f"{k}: {v}" for k, v in c.proofs.items()) or "nothing"


# ------------------------------------------------------------------ III.A.2


def _rows_III_A_2(dps: int = 40) -> list[Row]:
    """Section III.A.2: MARIONET-CRANE's IK solutions and their fold."""
    sols, branches = marionet_branches()
    rows = [Row("III.A.2.ik_solutions", "IK solutions with L0 <= 25 m at (1.196, 11.83, 2)",
                PAPER["III.A.2.ik_solutions"], len(sols), len(sols) == 2,
                f"seeded search, {sols.starts} starts, stopped: {sols.stopped}; each solution "
                "certified (Kantorovich); that there are no others is what the search found, "
                "not a proof", SEARCHED)]
    folds = [first_fold(b, dps) for b in branches if b.folds]
    if not folds:
        rows.append(Row("III.A.2.fold_x", "x_g of the fold", PAPER["III.A.2.fold_x"],
                        None, False, "no branch folded"))
        return rows
    f = folds[0]
    same = all(abs(g.value - f.value) <= g.radius + f.radius for g in folds[1:])
    paper_x = mpmath.mpf(PAPER["III.A.2.fold_x"])
    diff = float(abs(f.value - paper_x))
    rows.append(Row(
        "III.A.2.fold_x", "x_g at the fold (m)", PAPER["III.A.2.fold_x"], f.value_string,
        diff <= 1e-13 and f.certified,
        f"{f.digits} digits certified (Moore-Spence, Kantorovich, radius {f.radius:.1e}); the "
        f"paper's determinant system agrees: {f.agree}; both branches fold at the same point: "
        f"{same}; |computed - paper| = {diff:.1e} (must be <= 1e-13: the paper's last digits "
        "are float noise, and the preset cable data were fitted to the paper)",
        _fold_label(f)))
    c = f.classification
    assert c is not None  # first_fold classifies the fold
    rows.append(Row("III.A.2.fold_det_J", "|J| at the fold", PAPER["III.A.2.fold_det_J"],
                    round(c.det_J, 6), abs(c.det_J - 0.08538) < 5e-5,
                    "the paper prints 4 significant digits: agreement to 5e-5; evaluated at the "
                    "certified fold's centre", NUMERICAL))
    mfx = float(np.min(f.state["Fx"]))
    rows.append(Row("III.A.2.fold_min_Fx", "lowest Fx at the fold (N)",
                    PAPER["III.A.2.fold_min_Fx"], round(mfx, 6),
                    abs(mfx - 1.1115666) < 5e-7,
                    "reported as computed, not tuned: the preset cable data (fitted to the "
                    "fold location) give about 1.11170, 1e-4 relative from the paper's value; "
                    "evaluated at the certified fold's centre", NUMERICAL))
    rows.append(Row("III.A.2.fold_type", "singularity type at the fold",
                    PAPER["III.A.2.fold_type"], c.type, c.type == "full IK",
                    f"{c.summary()} ({f.dps} digits); proved: {_proofs_text(c)}; numerical: "
                    f"{'; '.join(m for m in c.notes if m.startswith('rank')) or 'nothing'}",
                    _fold_label(f, typed=True)))
    return rows


# ------------------------------------------------------------------ IV.A


def _rows_IV_A(tables: dict | None = None) -> list[Row]:
    """Section IV.A: COGIRO's lengths, its FK solutions there, and their branches' ends;
    Tables III and IV into ``tables["IV.A"]`` (see :func:`reproduce`)."""
    rob = robots.cogiro()
    try:
        normal, _ = cogiro_lengths(rob)
    except NoSolutionError:
        return [Row("IV.A.L0_1", "COGIRO L0_1 from the IK at (1, 0, 2)",
                    PAPER["IV.A.L0_1"], None, False, "no IK solution found", SEARCHED)]
    L0 = normal.L0
    rows = [Row("IV.A.L0_1", "COGIRO L0_1 from the IK at (1, 0, 2) (m)", PAPER["IV.A.L0_1"],
                round(float(L0[0]), 8), False,
                "not expected to agree: the paper's cable data, mass and tension distribution "
                "are unknown; sagedu assumes the MARIONET cable, 100 kg, and fixes the lengths "
                "of cables 7 and 8 (sagedu.analyses.default_fixed_lengths)",
                _label(normal, PROVED if normal.certificate.certified else NUMERICAL))]
    # the experiment starts from those lengths to 8 digits (sagedu.paper.COGIRO_L0); its
    # search and its branches are kept on disk (sagedu.memo)
    study = cogiro_fk_singularities(COGIRO_L0, robot=rob)
    fk = study.search
    rows.append(Row("IV.A.fk_solutions", "COGIRO FK solutions at those lengths",
                    PAPER["IV.A.fk_solutions"], len(fk), False,
                    f"multistart search (sagedu.fk_search) at the lengths to 8 digits "
                    f"(sagedu.paper.COGIRO_L0): {fk.starts} starts in {fk.seconds:.0f} s, "
                    f"stopped: {fk.stopped} (a stopping rule, not a proof: Good-Turing coverage "
                    f"{fk.coverage:.4f} and Chao1 estimate {fk.estimated_total:.1f}, both from "
                    f"the hits per solution {fk.hits}); different "
                    "data, so a different count is expected", SEARCHED))
    rows += _rows_IV_A_branches(study)
    rows += _rows_IV_A_stability(study, tables)
    if tables is not None:
        tables["IV.A"] = {
            "text": format_tables_III_IV(study),
            "table_III": table_III(study), "table_IV": table_IV(study),
            "paper_table_III": [{"sol": k, "c": c, "max_Fx": f}
                                for k, (c, f) in sorted(PAPER_TABLE_III.items())],
            "paper_table_IV": [{"sol": k, "L0_1": v and v[0], "det_J_FK": v and v[1],
                                "det_J": v and v[2]} for k, v in sorted(PAPER_TABLE_IV.items())],
        }
    return rows


def _rows_IV_A_branches(study) -> list[Row]:
    """Section IV.A's experiment: every FK branch along decreasing L0^1 to its end
    (:func:`sagedu.paper.cogiro_fk_singularities`)."""
    c = study.counts()
    ends = ", ".join(f"{k}: {c[k]}" for k in ("folds", "certified_folds", "stops_below_range",
                                              "left_range_high", "model_edge", "Fx_zero",
                                              "stalled", "max_steps") if c.get(k))
    data = ("COGIRO preset (assumed cables, mass and tensions: not the paper's data, so the "
            "counts compare in structure and order of magnitude, not in value)")
    pairs = ", ".join(f"{i + 1}-{j + 1}" for i, j in study.pairs()) or "none"
    types = ", ".join(f"{t}: {sum(e.type == t for e in study.ends)}" for t in
                      sorted({e.type for e in study.ends if e.type}))
    folds = [e.fold for e in study.ends if e.fold is not None]
    located = weakest(*(_fold_label(f) for f in folds)) if folds else NUMERICAL
    fol = [e.followed for e in study.ends if e.followed is not None]
    tubes = (f"; in proved parameter tubes (sagedu.analyses.prove_branch): "
             f"{sum(f.tubes for f in fol)} tubes in {sum(f.seconds for f in fol):.0f} s, "
             "branches proved end to end: "
             f"{sum(f.evidence == PROVED for f in fol)} of {len(study.ends)}, branches proved "
             f"up to their first fold: {sum(f.upto(1) == PROVED for f in fol)} (at most "
             f"{max(f.tubes for f in fol)} tubes per branch: past them, the float "
             "continuation's; each branch's followed pieces say which part is which)"
             if fol else "; followed by the float continuation only")
    by = {e.index: e for e in study.ends}
    pair_proved = sum(all(by[k].followed is not None and by[k].followed.upto(1) == PROVED
                          for k in ij) for ij in study.pairs())
    chains = [e for e in study.ends if e.chain or e.returns_to is not None]
    chain_proved = sum(e.followed is not None and e.followed.chain_evidence == PROVED
                       for e in chains)
    typed = weakest(*(_fold_label(f, typed=True) for f in folds)) if folds else NUMERICAL
    return [
        # an end below the range is where the float64 walk crossed L0^1 = 0.1
        Row("IV.A.stops_below_0.1", "branches reaching L0^1 < 0.1",
            PAPER["IV.A.stops_below_0.1"], c["stops_below_range"], False,
            f"{c['fk_solutions']} branches followed in {study.seconds:.0f} s; their ends: "
            f"{ends}{tubes}; {data}", NUMERICAL),
        Row("IV.A.pairs", "pairs of branches ending at the same fold (full FK)",
            PAPER["IV.A.pairs"], c["pairs"], False,
            f"proved to end at the same fold (sagedu.analyses.same_fold); pairs (branch "
            f"numbers): {pairs}; the paper's: 3-16, 10-15, 17-18, "
            f"24-50, 28-46, 37-41, 38-45; pairs whose two branches are proved (tubes) to reach "
            f"that fold: {pair_proved} of {len(study.pairs())}; {data}", located),
        Row("IV.A.non_parallel", "unpaired folds with J regular (not parallel-robot)",
            PAPER["IV.A.non_parallel"], c["non_parallel"], False,
            f"fold types (ranks proved in ball arithmetic): {types or 'none'}; {data}", typed),
        # the partner branches are followed in float64 (pseudo-arclength, homotopy)
        Row("IV.A.partners_found", "of those, partner branch shown",
            PAPER["IV.A.partners_found"], c["partners_found"],
            c["partners_found"] == c["non_parallel"],
            f"through the fold by pseudo-arclength, or by the paper's perturbation (< 0.01 mm) "
            f"and homotopy ({c['partners_by_perturbation']} by perturbation); partner branches "
            f"back at the starting lengths: {c['returned']} (partner chains proved in tubes: "
            f"{chain_proved} of {len(chains)}), new FK solutions found that way: "
            f"{c['found_by_partners']} ({c.get('found_by_partners_in_model', 0)} of them with "
            "every attachment below its anchor, the suspended model the search covers); agrees "
            "means every such fold has its partner, as in the paper", NUMERICAL),
        Row("IV.A.combined", "combined singularities (J_IK singular too)",
            PAPER["IV.A.combined"], c["combined"], c["combined"] == 0,
            f"J_IK's rank at each fold, proved in ball arithmetic; parallel-robot folds: "
            f"{c['parallel']}; agrees means none, as in the paper (among the folds these "
            "branches reach)", typed),
    ]


def _rows_IV_A_stability(study, tables: dict | None) -> list[Row]:
    """Issue 20 on section IV.A: the index along every branch, the stable FK solutions at both
    sets of lengths, the jump at the reference branch's fold (:mod:`sagedu.paper`, stability);
    the table into ``tables["IV.A.stability"]``. Every part is kept on disk (sagedu.memo)."""
    from sagedu.analyses._jumps import stability_events
    from sagedu.memo import cached
    from sagedu.paper._stability_iv import (
        cogiro_jump,
        cogiro_stable_counts,
        format_stability_IV,
    )

    branches = cached(stability_events, study)
    counts = cogiro_stable_counts()
    jump = cogiro_jump()
    by = {(r["lengths"], r["above_anchors"]): r for r in counts}
    rows = []
    for rid, name, what in (("IV.A.stable_fk_preset", "preset", "those lengths"),
                            ("IV.A.stable_fk_min_norm", "minimum-norm",
                             "the minimum-norm tensions' lengths (COGIRO_L0_MIN_TENSION)")):
        a, s = by[(name, True)], by[(name, False)]
        # the lengths are the IK's at (1, 0, 2): the FK solution there should be the one
        # stable equilibrium, in both models
        at_pose = all(r["stable"] == 1 and np.allclose(r["stable_poses"][0], [1, 0, 2, 0, 0, 0],
                                                       atol=1e-6) for r in (a, s))
        rows.append(Row(
            rid, f"COGIRO stable FK solutions at {what}", PAPER[rid], a["stable"], at_pose,
            f"of {a['solutions']} (attachments above anchors allowed, as the study): stable "
            f"solution(s) {a['stable_solutions']}, indices {a['indices']}; suspended model: "
            f"{s['stable']} of {s['solutions']} (solution(s) {s['stable_solutions']}, indices "
            f"{s['indices']}); each verdict {a['verdict_evidence']} (arb L D L^T of K on the "
            "certified box); the count is the complete search's (a stopping rule); not in the "
            "paper: agrees means the one stable solution, in both models, is the FK solution at "
            "the IK pose (1, 0, 2) these lengths come from", a["evidence"]))
    folds = [f for b in branches for f in b.folds]
    by_one = sum(f.changes_by_one for f in folds)
    sides = sum(f.stable_side is not None for f in folds)
    ev = weakest(*(f.evidence for f in folds)) if folds else NUMERICAL
    rows.append(Row(
        "IV.A.index_at_folds", "folds where the index of K changes by exactly one",
        PAPER["IV.A.index_at_folds"], by_one, by_one == len(folds),
        f"of {len(folds)} turns of the {len(branches)} branches (first folds and partner "
        f"chains), the index at the last regular point before each turn and the first after "
        f"it (certified points); {sides} of them have a stable side; branches stable at their "
        f"start: {[b.branch + 1 for b in branches if b.start.stable]}, stable down to their "
        f"fold: {[b.branch + 1 for b in branches if b.stable_to_fold]}; agrees means every "
        "fold is a saddle-node (one eigenvalue through zero); that the two points lie on the "
        "branches meeting there is the float continuation's", ev))
    q = np.asarray(jump.landing.state["pose"], dtype=float)
    named = jump.lands_on is not None and jump.identity_evidence == PROVED
    rows.append(Row(
        "IV.A.jump", "past the reference branch's fold the platform lands on FK solution",
        PAPER["IV.A.jump"], None if jump.lands_on is None else jump.lands_on + 1,
        named and bool(jump.landing_stability.stable),
        f"branch {jump.branch + 1}'s fold at L0^1 = {jump.fold_value[:10]}; released at "
        f"L0^1 = {jump.L0[0]} ({jump.delta:g} m past it) along the fold's null vector, "
        f"steepest descent of the energy (dW/dt = -M^-1 E_s, M = diag(1, 1, 1, l^2, l^2, l^2), "
        f"linearly implicit Euler, {jump.path.steps} steps, C moved {jump.path.length:.3f} m, "
        f"energy {jump.path.energy[-1]:.4g} J): lands at C = ({q[0]:.4f}, {q[1]:.4f}, "
        f"{q[2]:.4f}) m, angles ({q[3]:.3f}, {q[4]:.3f}, {q[5]:.3f}) rad, "
        f"{jump.landing_stability.label()} ({jump.landing_evidence}); solution number in the "
        f"complete search there ({len(jump.solutions or [])} solutions, stable: "
        f"{[k + 1 for k in jump.stable_solutions]}), identity {jump.identity_evidence}; that "
        "the platform goes there rests on the float flow: numerical", jump.evidence))
    if tables is not None:
        tables["IV.A.stability"] = {
            "text": format_stability_IV(branches, counts, jump),
            "branches": [b.to_dict() for b in branches], "stable_counts": counts,
            "jump": jump.to_dict(max_points=100)}
    return rows


#: What each section computes (progress reports).
_SECTION_WORK = {
    "III.A.1": "ranks at the symmetric pose of symmetric-six",
    "III.A.2": "MARIONET-CRANE: IK search, both branches along x, the fold to 40 digits",
    "IV.A": "COGIRO: IK at (1, 0, 2), the multistart FK search at its lengths, then every FK "
            "branch along decreasing L0^1 to its end, the stability along them and the jump "
            "past the reference fold (all kept on disk: sagedu.memo)",
}


def reproduce(only: str | None = None, dps: int = 40,
              progress: bool | Callable[[str], None] = False,
              tables: dict | None = None) -> list[Row]:
    """Compute the rows of the sections asked (``"III"``, ``"III.A.2"``, ``"IV"`` ...).

    ``dps``: working digits of section III (the symmetric solution, the fold, their
    classifications); ranks and types do not depend on it (30, 50 and 80 agree).

    Parameters
    ----------
    only : str, optional
        A section or a prefix of one (:data:`SECTIONS`).
    dps : int
        Working digits of section III.
    progress : bool or callable
        True: a line on stderr after each section; a callable: called with a status string
        (rows done of rows, the section running) before and after each section.
    tables : dict, optional
        Filled with the tables of the sections computed: ``tables["IV.A"]`` has ``text``
        (:func:`sagedu.paper.format_tables_III_IV`), ``table_III``, ``table_IV`` (this
        computation's, :func:`sagedu.paper.table_III` ...) and ``paper_table_III``,
        ``paper_table_IV`` (the paper's).

    Returns
    -------
    list of Row
        In the order of :data:`SECTIONS`.

    Raises
    ------
    InvalidInputError
        ``only`` matches no section.
    sagedu.errors.Interrupted
        On Ctrl-C; its ``partial`` is the list of the rows of the sections completed.

    Examples
    --------
    Section III.A.1, the ranks at the symmetric pose (some seconds: the ranks are confirmed at
    60 digits):

    >>> rows = reproduce("III.A.1")  # doctest: +SKIP
    >>> [(r.id, r.computed, r.agrees) for r in rows]  # doctest: +SKIP
    [('III.A.1.rank_J', 3, True), ('III.A.1.rank_J_IK', 15, True)]
    >>> reproduce("V")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: unknown section 'V'; sections are III.A.1, III.A.2, IV.A ...
    """
    from sagedu.errors import Interrupted

    wanted = [s for s in SECTIONS if only is None or s.startswith(only)]
    if not wanted:
        raise InvalidInputError(f"unknown section {only!r}; sections are "
                                f"{', '.join(SECTIONS)} (or a prefix such as III)")
    total = sum(1 for k in PAPER if any(k.startswith(s + ".") for s in wanted))
    report = progress if callable(progress) else None
    rows: list[Row] = []
    try:
        for s in wanted:
            t0 = time.perf_counter()
            if report is not None:
                report(f"{len(rows)} of {total} rows done; section {s}: {_SECTION_WORK[s]}")
            if s == "III.A.1":
                rows += _rows_III_A_1(dps)
            elif s == "III.A.2":
                rows += _rows_III_A_2(dps)
            elif s == "IV.A":
                rows += _rows_IV_A(tables)
            if progress is True:
                print(f"[{s}: {len(rows)} of {total} rows, {time.perf_counter() - t0:.1f} s]",
                      file=sys.stderr)
            if report is not None:
                report(f"{len(rows)} of {total} rows done")
    except KeyboardInterrupt as exc:
        raise Interrupted(rows, "reproduce") from exc
    return rows


def format_table(rows: list[Row]) -> str:
    """A plain-text table of the rows.

    Parameters
    ----------
    rows : list of Row

    Returns
    -------
    str
        A header, a rule, then per row one line of values and two indented lines: its note and
        its evidence in words (:func:`sagedu.evidence.describe`).

    Examples
    --------
    >>> table = format_table([Row("III.A.1.rank_J", "rank J", 3, 3, True, "scaled")])
    >>> for line in table.splitlines():
    ...     print(line.rstrip())
    id              paper  computed  agrees
    --------------  -----  --------  ------
    III.A.1.rank_J  3      3         yes
        scaled
        evidence: numerical (floating-point evidence only)
    """
    head = ("id", "paper", "computed", "agrees")
    data = [(r.id, "-" if r.paper is None else str(r.paper), str(r.computed),
             "yes" if r.agrees else "no") for r in rows]
    widths = [max(len(h), *(len(d[k]) for d in data)) for k, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    for r, d in zip(rows, data, strict=True):
        lines.append("  ".join(c.ljust(w) for c, w in zip(d, widths, strict=True)))
        lines.append("    " + r.note)
        lines.append("    evidence: " + describe(r.evidence))
    return "\n".join(lines)


# names that lived here before sagedu.paper and sagedu.figures existed
_MOVED = {"symmetric_solution": "paper", "marionet_branches": "paper", "first_fold": "paper",
          "MARIONET_POSE": "paper", "figure_3": "figures", "figure_4": "figures",
          "figures": "figures"}


def __getattr__(name: str):
    """The names that moved to :mod:`sagedu.paper` and :mod:`sagedu.figures`, with a warning."""
    if name in _MOVED:
        import importlib
        import warnings

        where = _MOVED[name]
        warnings.warn(f"sagedu.paper.{name} moved to sagedu.{where}.{name}",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(f".{where}", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
