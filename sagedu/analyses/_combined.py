"""Combined singularities (the paper's conclusion): states where both ``J_IK`` and ``J_FK``
are singular, searched along traced fold curves.

Along a fold curve one of the two is singular: ``J_IK`` along an IK fold (*sing*) curve of a
plane of poses (:func:`sagedu.analyses.cross_section`), ``J_FK`` along an FK fold curve in a
plane of two lengths (:func:`sagedu.analyses.trace_fk_fold_curve`). A sign change of the other
determinant between two consecutive points (:func:`sagedu.continuation.sign_brackets`, an exact
zero counted) brackets a point where it is singular too; :func:`locate_combined` finds it by
Newton on :class:`sagedu.analyses.CombinedSystem` (two Moore-Spence blocks sharing the state:
square) and certifies it in ball arithmetic (Kantorovich).

Evidence: a certified located point is ``"proved"`` (a ball that contains a true state where
both blocks are singular); its type (FK curves: :func:`sagedu.analyses.classify`, ranks proved
in ball arithmetic at the float centre) is ``"proved_at_point"`` at most; the search itself is
``"searched"``: no other bracket along the traced curves (their extent is stated), which is not
a proof that no combined singularity exists elsewhere or between two traced points.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.analyses._classify import classify
from sagedu.analyses._cross_sections import CrossSection
from sagedu.analyses._fk_curves import (
    FK_CURVE_LENGTHS,
    fk_full_system,
    given_lengths,
    trace_fk_fold_curve,
)
from sagedu.continuation._bracket import bracket_point, sign_brackets
from sagedu.continuation._corrector import null_vector
from sagedu.continuation._curves import Curve, solve_square
from sagedu.errors import Interrupted, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, SEARCHED, Evidence
from sagedu.solvers._certify import certify
from sagedu.systems._augmented import full_system
from sagedu.systems._curve_systems import CombinedSystem
from sagedu.systems._protocol import scaled_jacobian

__all__ = ["locate_combined", "CombinedSearch", "combined_singularities", "CombinedFKSearch",
           "combined_search"]


def locate_combined(curve: Curve, k: int, L0: Sequence | None = None,
                    given: Sequence[str] = ()) -> dict:
    """Locate and certify the combined singularity bracketed between points ``k - 1`` and
    ``k`` of a fold curve (classified on an FK fold curve).

    The curve's own Moore-Spence block gives one null vector (the curve's ``v``); the other
    block's is the smallest right singular vector of its scaled Jacobian columns at the
    bracket's secant point. Newton (float64) on :class:`sagedu.analyses.CombinedSystem` from
    there, then a Kantorovich certificate in ball arithmetic:

    * an IK fold curve of a plane (``kind == "sing"``): the bracket is a sign change of
      ``det J_FK``; the plane's fixed coordinates as written;
    * an FK fold curve (``kind == "fk_sing"``, :func:`sagedu.analyses.trace_fk_fold_curve`):
      the bracket is a sign change of ``det J_IK`` of the square IK with ``given`` lengths;
      the family's fixed lengths ``L0`` as written; the point is then classified
      (:func:`sagedu.analyses.classify`, its ranks proved in ball arithmetic at the located
      float point).

    Parameters
    ----------
    curve : Curve
    k : int
        The bracket (:func:`sagedu.continuation.sign_brackets` of the monitor).
    L0 : sequence of n numbers or decimal strings, optional
        FK curves: the family's lengths (those of the curve's plane are free).
    given : sequence of str
        FK curves: the square IK's given lengths.

    Returns
    -------
    dict
        ``point`` (the curve's two plane coordinates), ``located``, ``certified``, ``radius``
        (the certificate's existence radius, scaled units), ``digits`` (its guaranteed
        significant digits), ``L0``, ``state`` and ``evidence`` (``"proved"`` for a certified
        point, else ``"numerical"``); on an FK curve also ``type``, ``types``, ``ranks``,
        ``proofs``, ``confirmed``, ``rank_evidence`` (per matrix: a full rank proved at the
        located point is ``"proved_at_point"``, a rank deficiency from singular values
        ``"numerical"``) and ``type_evidence`` (the weakest of them, what backs the type:
        :attr:`sagedu.analyses.Classification.evidence`). Not located: ``point`` (the secant
        point), ``note``.

    Examples
    --------
    ``tests/test_fk_curves.py`` locates a bracket constructed on a traced curve.
    """
    fc = curve.system
    robot = fc.aug.robot
    names = [fc.aug.names[c] for c in curve.coords]
    fk = curve.kind == "fk_sing"
    d = curve.dets["det_J_IK" if fk else "det_J_FK"]
    wk = bracket_point(d, curve.w, k)
    y, v = fc.split(wk)
    if fk:
        if L0 is None:
            raise InvalidInputError("an FK fold curve needs the family's lengths L0")
        full = fk_full_system(robot, L0)
        st = fc.aug.state(y)
        y6 = np.asarray(full.pack(q=st["pose"], L0=st["L0"], Fx=st["Fx"], Fz=st["Fz"],
                                  alpha=st["alpha"]), dtype=float)
        fixed: Any = {f"L0_{i + 1}": L0[i] for i in range(robot.n)
                      if f"L0_{i + 1}" not in names}
        # the other block: the square IK's columns (every cable unknown but the given lengths)
        other = [j for j in range(len(full.layout.pose_unknowns), full.n_unknowns)
                 if full.names[j] not in set(given)]
    else:
        q, L0v, Fx, Fz, al = fc.aug.unpack(y)
        full = full_system(robot, q)
        y6 = full.pack(q=q, L0=L0v, Fx=Fx, Fz=Fz, alpha=al)
        fixed, given = curve.plane, ()
        # the other block: J_FK's columns (every unknown but the lengths)
        other = [j for j, nm in enumerate(full.names) if not nm.startswith("L0_")]
    n_other = null_vector(scaled_jacobian(full, y6)[:, other]) * full.unknown_scale(y6)[other]
    v = np.asarray(v, dtype=float)
    v_ik, u_fk = (n_other, v) if fk else (v, n_other)
    cs = CombinedSystem(full, fixed, y6, v_ik, u_fk, given=given)
    w = solve_square(cs, cs.pack(cs.reduce(y6), v_ik, u_fk), max_iter=40)
    if w is None:
        return {"point": [float(x) for x in wk[list(curve.coords)]], "located": False,
                "certified": False, "note": "Newton on the combined system did not converge",
                "evidence": NUMERICAL}
    cert = certify(cs, w)
    y_full = cs.expand(cs.split(w)[0])
    st6 = full.state(y_full)
    out: dict[str, Any] = {
        "point": [float(y_full[full.names.index(nm)]) for nm in names],
        "located": True, "certified": bool(cert.certified), "radius": cert.existence_radius,
        "digits": int(cert.digits) if cert.certified else 0,
        "L0": [float(x) for x in st6["L0"]],
        "evidence": PROVED if cert.certified else NUMERICAL}
    if fk:
        cl = classify(robot, st6["pose"], st6["L0"], st6["Fx"], st6["Fz"], st6["alpha"],
                      kind="FK")
        out.update({"type": cl.type, "types": list(cl.types),
                    "ranks": {"J": cl.rank_J, "J_IK": cl.rank_J_IK, "J_FK": cl.rank_J_FK},
                    "proofs": dict(cl.proofs), "confirmed": bool(cl.confirmed),
                    # ranks proved at the float centre of the ball, not on the ball; the
                    # type rests on its weakest rank claim
                    "rank_evidence": dict(cl.rank_evidence), "type_evidence": cl.evidence})
    out["state"] = st6
    return out


@dataclass
class CombinedSearch:
    """The search for combined singularities along traced fold curves.

    Attributes
    ----------
    found : list of dict
        Each located point (:func:`locate_combined`): ``point`` (plane), ``certified``,
        ``radius``, ``evidence``, ``state``.
    brackets : int
        Sign changes of ``det J_FK`` seen along the fold curves.
    extent : list of dict
        What was searched: per fold curve its plane, number of points, arclength in the plane
        (m), the range of ``det J_FK`` (scaled) along it, and its ends.
    evidence : str
        ``"searched"``: the brackets along these traced curves, nothing beyond them.
    """

    found: list
    brackets: int
    extent: list

    @property
    def evidence(self) -> Evidence:
        """``"searched"`` (the class docstring)."""
        return SEARCHED

    def to_dict(self) -> dict:
        """JSON-ready (the located points without their ``state``)."""
        found = [{k: v for k, v in f.items() if k != "state"} for f in self.found]
        return {"found": found, "brackets": self.brackets, "extent": self.extent,
                "evidence": self.evidence}


def combined_singularities(sections: Any) -> CombinedSearch:
    """Search the fold curves of cross-sections for combined singularities.

    Along each traced fold curve ``J_IK`` is singular; a sign change of ``det J_FK`` between
    two consecutive points (or an exact zero) brackets a point where ``J_FK`` is singular
    too. Each bracket is located and certified by :func:`locate_combined`.

    Parameters
    ----------
    sections : CrossSection or list of CrossSection

    Returns
    -------
    CombinedSearch

    Examples
    --------
    >>> search = combined_singularities([])
    >>> search.brackets, search.found, search.extent
    (0, [], [])
    """
    if isinstance(sections, CrossSection):
        sections = [sections]
    found, extent, brackets = [], [], 0
    for sec in sections:
        for c in sec.curves:
            if c.kind != "sing":
                continue
            d = c.dets["det_J_FK"]
            extent.append({"plane": f"{sec.plane.fixed}={sec.plane.value}",
                           "points": len(c.w),
                           "length": float(np.sum(np.linalg.norm(np.diff(c.points, axis=0),
                                                                 axis=1))),
                           "det_J_FK_range": [float(np.min(d)), float(np.max(d))],
                           "ends": [c.points[0].tolist(), c.points[-1].tolist()]})
            for k in sign_brackets(d):
                brackets += 1
                found.append(locate_combined(c, int(k)))
    return CombinedSearch(found, brackets, extent)


@dataclass
class CombinedFKSearch:
    """The search for combined singularities along two-parameter FK fold curves.

    Attributes
    ----------
    params : (str, str)
        The plane's lengths.
    box : tuple
        Their ranges, m.
    given : tuple of str
        The square IK's given lengths.
    curves : list of Curve
        One per seed fold not already on a traced curve.
    seeds : list of int
        For each curve, the index into the study's ``ends`` of its first seed fold.
    on_curve : dict
        Seed folds found on a curve traced earlier: end index -> curve index.
    found : list of dict
        :func:`locate_combined` for each bracket.
    options : dict
        The tracing options (step control).
    interrupted : bool
    seconds : float
    skipped : list of dict
        Seed folds where no curve could be started (``end``, ``reason``).
    folds : list of dict
        Every seed fold: ``end`` (index into the study's ``ends``) and ``point`` (its two
        lengths).
    evidence : str
        ``"searched"``: the brackets along the traced curves within the box (their extent,
        :meth:`extent`), not a proof that no combined singularity exists elsewhere. Each
        curve's ``followed`` (:meth:`sagedu.continuation.Curve.follow_in_tubes`) says what
        backs its trace: the FK fold curves are float traces (``"numerical"``: their
        Moore-Spence systems hold first derivatives, whose tube test would need third ones),
        so no piece of them is proved free of a combined singularity (that would take a tube
        with the IK monitor's enclosure over its box bounded away from 0).
    """

    params: tuple
    box: tuple
    given: tuple
    curves: list
    seeds: list
    on_curve: dict
    found: list
    options: dict
    interrupted: bool = False
    seconds: float = 0.0
    skipped: list = field(default_factory=list)
    folds: list = field(default_factory=list)

    @property
    def evidence(self) -> Evidence:
        """``"searched"`` (the class docstring)."""
        return SEARCHED

    def extent(self) -> list[dict]:
        """What was searched, per curve: the points, the length of the curve in the plane
        (m), the ends' reasons, the ranges of the monitors, the largest residual and the
        certified sample."""
        out = []
        for i, c in enumerate(self.curves):
            P = c.points
            out.append({
                "curve": i, "seed": self.seeds[i], "points": len(P),
                "length": float(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))),
                "range": [[float(P[:, j].min()), float(P[:, j].max())] for j in (0, 1)],
                "closed": bool(c.closed), "stopped": list(c.stopped),
                "min_sigma_J_IK": float(np.min(c.dets["sigma_J_IK"])),
                "min_abs_det_J_IK": float(np.min(np.abs(c.dets["det_J_IK"]))),
                "max_sigma_J_FK": float(np.max(c.dets["sigma_J_FK"])),
                "min_Fx": float(np.min(c.dets["min_Fx"])),
                "max_residual": float(np.max(c.residuals)),
                "brackets": sum(e.kind == "det_J_IK_sign" for e in c.events),
                "stalls": [e.note for e in c.events if e.kind == "stall"],
                "types": sorted(set(c.types.values())),
                "certified": [bool(ct.certified) for _, ct in sorted(c.certificates.items())],
                "followed": _followed(c), "seconds": c.seconds})
        return out

    def summary(self) -> str:
        """The conclusion in one paragraph (numbers measured, not assumed)."""
        ext = self.extent()
        if not ext:
            return "no FK fold curve traced"
        total = sum(e["points"] for e in ext)
        length = sum(e["length"] for e in ext)
        msig = min(e["min_sigma_J_IK"] for e in ext)
        nb = sum(e["brackets"] for e in ext)
        combined = [f for f in self.found if f.get("certified") and "combined" in f["types"]]
        text = (f"{len(ext)} FK fold curves traced in ({self.params[0]}, {self.params[1]}) "
                f"within {self.box} ({total} points, total length {length:.3g} m); "
                f"min sigma_min/sigma_max of the scaled J_IK along them {msig:.2e}; "
                f"{nb} sign change(s) of det J_IK (square IK, {', '.join(self.given)} given)")
        if self.found:
            cert = sum(bool(f.get("certified")) for f in self.found)
            types = sorted({f["type"] for f in self.found if f.get("located")})
            text += (f", {cert} located and certified (proved), classified {types} (ranks "
                     "proved at the located float points, not on their certified balls)")
        text += (f"; {len(combined)} combined singularit{'y' if len(combined) == 1 else 'ies'}"
                 " (J_IK rank-deficient at an FK fold) found along these curves (searched: "
                 "not a proof of absence elsewhere)")
        tubed = sum(e["followed"]["evidence"] == PROVED for e in ext)
        text += (f"; what is proved along them: {tubed} of {len(ext)} curves followed in proved "
                 "tubes" + ("" if tubed else " (the FK fold curves are Moore-Spence systems, "
                            "float traces: their tube test needs third derivatives, which the "
                            "interval kernels do not give), so no piece of these curves is "
                            "proved free of combined singularities; between traced points "
                            "the search is float only"))
        if self.interrupted:
            text += " (interrupted: partial)"
        return text

    def to_dict(self) -> dict:
        """JSON-ready."""
        found = [{k: v for k, v in f.items() if k != "state"} for f in self.found]
        return {"params": list(self.params), "box": list(self.box), "given": list(self.given),
                "extent": self.extent(), "on_curve": {str(k): v for k, v in
                                                      self.on_curve.items()},
                "found": found, "options": self.options, "skipped": self.skipped,
                "folds": self.folds,
                "interrupted": self.interrupted, "seconds": self.seconds,
                "summary": self.summary(), "evidence": self.evidence}


def _followed(curve: Curve) -> dict:
    """What backs a traced curve (:attr:`sagedu.continuation.Curve.followed`, computed when
    not yet asked: the float trace for a fold curve)."""
    if curve.followed is None:
        curve.follow_in_tubes()
    return dict(curve.followed or {})


def _on_curve(curve: Curve, state: dict, tol: float = 1e-6) -> bool:
    """Whether a fold state lies on a traced curve: within ``tol`` of its polyline in the
    plane's lengths and the pose (where distinct folds at one length differ)."""
    fc = curve.system
    y = np.asarray(fc.aug.pack(q=state["pose"], L0=state["L0"], Fx=state["Fx"],
                               Fz=state["Fz"], alpha=state["alpha"]), dtype=float)
    cols = [*range(6), *curve.coords]
    Y = curve.w[:, cols]
    p = y[cols]
    # the same orientation may come with angles 2 pi apart (from two branches' continuations)
    near = Y[int(np.argmin(np.linalg.norm(Y[:, 6:] - p[6:], axis=1)))]
    p[3:6] += 2 * np.pi * np.round((near[3:6] - p[3:6]) / (2 * np.pi))
    seg = np.diff(Y, axis=0)
    if not len(seg):
        return bool(np.linalg.norm(Y[0] - p) < tol)
    L2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-300)
    t = np.clip(np.einsum("ij,ij->i", p - Y[:-1], seg) / L2, 0.0, 1.0)
    # a chord of a curved polyline: the pose moves by ~ kappa h^2 between points
    dist = np.linalg.norm(Y[:-1] + t[:, None] * seg - p, axis=1)
    return bool(np.min(dist) < max(tol, 1e-2 * float(np.sqrt(L2.max()))))


def combined_search(study: Any, L0: Any, box: Any, *, params: Any = FK_CURVE_LENGTHS,
                    given: Any = None, h: float = 0.02,
                    h_max: float = 0.2, chord_tol: float = 1e-3, max_points: int = 400,
                    max_segments: int = 8, max_curves: int | None = None,
                    certify_count: int = 3, classify_count: int = 6,
                    progress: Any = False) -> CombinedFKSearch:
    """Trace the FK fold curve of every certified fold of a section-IV study and search it
    for combined singularities (module docstring).

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
        :func:`sagedu.paper.cogiro_fk_study`.
    L0 : sequence of n numbers or decimal strings
        The study's lengths (the fixed ones of the family).
    box : (min1, max1, min2, max2)
        The lengths' ranges, m.
    params, given, h, h_max, chord_tol, max_points, max_segments, certify_count, \
classify_count :
        As :func:`sagedu.analyses.trace_fk_fold_curve`.
    max_curves : int, optional
        Stop after that many curves.
    progress : bool or callable
        A tqdm bar over the seed folds, or ``progress(text)`` before each.

    Returns
    -------
    CombinedFKSearch
        ``interrupted`` after Ctrl-C (what was traced until then).

    Examples
    --------
    >>> from sagedu.paper import cogiro_combined_search
    >>> search = cogiro_combined_search(short=True)  # doctest: +SKIP
    """
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    robot = study.robot
    seeds = [k for k, e in enumerate(study.ends) if e.fold is not None and e.certified]
    box = tuple(float(v) for v in box)
    if len(box) != 4 or not (box[0] < box[1] and box[2] < box[3]):
        raise InvalidInputError(f"box must be MIN1 MAX1 MIN2 MAX2, got {box}")
    if given is None and seeds:
        given = given_lengths(robot, study.ends[seeds[0]].fold.state)
    given = tuple(given or ())
    options = {"h": h, "h_max": h_max, "chord_tol": chord_tol, "max_points": max_points,
               "max_segments": max_segments}
    out = CombinedFKSearch(tuple(params), box, given, [], [], {}, [], options)
    for k in seeds:
        st = study.ends[k].fold.state
        out.folds.append({"end": k, "point": [float(st["L0"][int(p.split("_")[1]) - 1])
                                              for p in params]})
    say = progress if callable(progress) else None
    bar = tqdm(seeds, desc="FK fold curves", disable=None if progress is True else True,
               leave=False)
    try:
        for j, k in enumerate(bar):
            if say is not None:
                say(f"fold {j + 1} of {len(seeds)}: {len(out.curves)} curve(s), "
                    f"{len(out.found)} bracket(s)")
            st = study.ends[k].fold.state
            hit = next((i for i, c in enumerate(out.curves) if _on_curve(c, st)), None)
            if hit is not None:
                out.on_curve[k] = hit
                continue
            if max_curves is not None and len(out.curves) >= max_curves:
                break
            try:
                c = trace_fk_fold_curve(robot, L0, st, box, params=params, given=given, h=h,
                                        h_max=h_max, chord_tol=chord_tol,
                                        max_points=max_points, max_segments=max_segments,
                                        certify_count=certify_count,
                                        classify_count=classify_count)
            except (SageduError, np.linalg.LinAlgError) as exc:
                out.skipped.append({"end": k, "reason": str(exc)})
                continue
            out.curves.append(c)
            out.seeds.append(k)
            for e in c.events:
                if e.kind == "det_J_IK_sign":
                    out.found.append({"curve": len(out.curves) - 1, "index": e.index,
                                      **locate_combined(c, e.index, L0, given)})
            bar.set_postfix(curves=len(out.curves), brackets=len(out.found))
    except KeyboardInterrupt as exc:
        out.interrupted = True
        out.seconds = time.perf_counter() - t0
        raise Interrupted(out, "combined-singularity search") from exc
    finally:
        bar.close()
    out.seconds = time.perf_counter() - t0
    return out

