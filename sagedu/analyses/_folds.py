"""A fold of a branch located to many digits, certified, and classified (paper section III.A.2).

:func:`locate_fold` solves the Moore-Spence system of the fold
(:class:`sagedu.systems.MooreSpence`: the parameter an unknown, with the null vector of
``F_u``) by Newton in float64, then at the working precision, and proves a root of it near the
result by the Kantorovich theorem in ball arithmetic (:func:`sagedu.solvers.certify`); the
paper's determinant system (:class:`sagedu.systems.DeterminantSystem`) is solved from the same
start for comparison. The certificate's enclosure, turned into a box of states, is where the
fold's ranks are proved (:func:`sagedu.analyses.classify` and the corank from the null vector).

A :class:`Fold` says what backs it (:attr:`Fold.evidence`): ``"proved"`` when the Moore-Spence
root is certified (a true fold of the robot as written lies within ``radius`` of ``value``),
``"numerical"`` otherwise.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import mpmath
import numpy as np

from sagedu.analyses._classify import Classification, classify, prove_ranks
from sagedu.errors import ConvergenceError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, weakest
from sagedu.numbers._backend import MPMATH
from sagedu.solvers._certify import Certificate, certified_digits, certify
from sagedu.solvers._newton import NewtonResult, newton
from sagedu.systems._fold_systems import DeterminantSystem, MooreSpence
from sagedu.systems._parameters import state_value
from sagedu.systems._system import System

__all__ = ["Fold", "fold_value", "locate_fold"]


@dataclass
class Fold:
    """A located and (if ``certified``) proved fold of a branch.

    ``value`` is the parameter at the fold (mpmath number), ``value_string`` its certified
    digits, ``radius`` the proved bound on ``|value - true fold|``. ``det_value`` is the
    parameter from the paper's determinant system and ``agree`` whether it lies within the
    Moore-Spence enclosure (plus its own Newton accuracy).

    Attributes
    ----------
    parameter : str
    value : mpmath number
        The parameter at the fold.
    value_string : str
        Its certified digits.
    digits : int
        Certified significant digits of ``value``.
    radius : float
        Proved bound on ``|value - true fold|`` (inf if not certified).
    certified : bool
    certificate : Certificate or None
        The Kantorovich certificate of the Moore-Spence system.
    det_value : mpmath number
        The fold's parameter from the paper's system ``G_1`` (nan if Newton failed there).
    agree : bool
    state : dict
        Float64 ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` at the fold.
    aug : System
        The augmented system (parameter free).
    y, v : ndarray
        The fold point of ``aug`` and the null vector (mpmath numbers).
    classification : Classification or None
    seconds : float
    dps : int
        Working digits.
    system : MooreSpence or None
        The system certified (its ``l`` normalises ``v``).
    evidence : str
        ``"proved"`` when certified (a true fold of the robot as written lies within
        ``radius`` of ``value``: the Kantorovich theorem on the Moore-Spence system), else
        ``"numerical"``. What backs the fold's type is ``classification.evidence``.

    Examples
    --------
    The fold of MARIONET-CRANE's first two branches in ``x_g`` (section III.A.2; a search and
    a continuation of some seconds):

    >>> from sagedu.paper import first_fold, marionet_branches
    >>> _, branches = marionet_branches()  # doctest: +SKIP
    >>> fold = first_fold(branches[0])  # doctest: +SKIP
    >>> fold.certified, fold.agree, fold.digits >= 30  # doctest: +SKIP
    (True, True, True)
    """

    parameter: str
    value: Any
    value_string: str
    digits: int
    radius: float
    certified: bool
    certificate: Certificate | None
    det_value: Any
    agree: bool
    state: dict
    aug: System
    y: np.ndarray
    v: np.ndarray
    classification: Classification | None = None
    seconds: float = 0.0
    dps: int = 40
    #: the Moore-Spence system the certificate is about (:func:`sagedu.analyses.same_fold`
    #: certifies another fold's point in it)
    system: MooreSpence | None = None

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` for a certified fold, else ``"numerical"`` (class docstring)."""
        return PROVED if self.certified else NUMERICAL

    def to_dict(self, branch: int | None = None) -> dict:
        """JSON-ready description (the CLI's ``--json`` fold entries).

        Parameters
        ----------
        branch : int, optional
            Branch number, put first when given.

        Returns
        -------
        dict
            ``parameter``, ``value`` (the certified digits), ``digits``, ``type``, ``det_J``,
            ``min_Fx``, ``certified``, ``radius``, ``paper_system_value``, ``methods_agree``,
            ``evidence`` (of the location), ``type_evidence`` and ``rank_evidence`` (of the
            type and ranks, :attr:`sagedu.analyses.Classification.evidence`; None if not
            classified).

        Examples
        --------
        A hand-made fold (values invented) shows the layout:

        >>> state = {"Fx": np.array([3.0, 1.5]), "L0": np.array([10.0, 12.0])}
        >>> fold = Fold("x", mpmath.mpf("1.25"), "1.25", 3, 1e-3, True, None,
        ...             mpmath.mpf("1.25"), True, state, None, np.zeros(0), np.zeros(0))
        >>> d = fold.to_dict(branch=1)
        >>> list(d)[:3], d["min_Fx"], d["type"], d["evidence"]
        (['branch', 'parameter', 'value'], 1.5, None, 'proved')
        """
        c = self.classification
        d = {"parameter": self.parameter, "value": self.value_string, "digits": self.digits,
             "type": c.type if c else None, "det_J": c.det_J if c else None,
             "min_Fx": float(np.min(self.state["Fx"])), "certified": self.certified,
             "radius": self.radius, "paper_system_value": mpmath.nstr(self.det_value, 30),
             "methods_agree": self.agree, "evidence": self.evidence,
             "type_evidence": c.evidence if c else None,
             "rank_evidence": dict(c.rank_evidence) if c else None}
        if branch is not None:
            d = {"branch": branch, **d}
        return d


def fold_value(fold: Fold, quantity: str) -> float:
    """A quantity at a located fold, as :func:`sagedu.continuation.branch_values` gives it
    along a branch.

    Parameters
    ----------
    fold : Fold
    quantity : str
        A cable quantity (``"L0_1"`` ...), ``"det"`` (0 at a fold), ``"det_J"`` or
        ``"min_Fx"``.

    Returns
    -------
    float
        NaN for ``"det_J"`` when the fold was not classified.

    Examples
    --------
    A hand-made fold (values invented):

    >>> state = {"Fx": np.array([3.0, 1.5]), "L0": np.array([10.0, 12.0])}
    >>> fold = Fold("x", mpmath.mpf("1.25"), "1.25", 3, 1e-3, True, None,
    ...             mpmath.mpf("1.25"), True, state, None, np.zeros(0), np.zeros(0))
    >>> fold_value(fold, "L0_2"), fold_value(fold, "det"), fold_value(fold, "min_Fx")
    (12.0, 0.0, 1.5)
    >>> math.isnan(fold_value(fold, "det_J"))
    True
    """
    if quantity == "det":
        return 0.0
    if quantity == "det_J":
        return float(fold.classification.det_J) if fold.classification else math.nan
    if quantity == "min_Fx":
        return float(np.min(fold.state["Fx"]))
    return state_value(fold.state, quantity)


def _null_vector(A: np.ndarray) -> np.ndarray:
    """The right singular vector of the smallest singular value."""
    _, _, Vt = np.linalg.svd(A)
    return Vt[-1]


def _digits_string(x: Any, radius_abs: float) -> tuple[str, int]:
    """Decimal digits of x that the enclosure ``x +- radius`` guarantees (last one +-1)."""
    if radius_abs <= 0:
        return mpmath.nstr(x, 40), 40
    if x == 0:
        return "0", 0
    digits = certified_digits(x, radius_abs)
    return mpmath.nstr(x, digits, strip_zeros=False), digits


#: Scaled residual of the float64 Moore-Spence iterate accepted as the start of the mpmath
#: refinement when the float64 corrections do not reach Newton's tolerance (rounding noise)
_FLOAT_FOLD_RESIDUAL = 1e-9
#: Digits beyond ``dps`` at which :func:`locate_fold` works (cancellation at high tension)
_GUARD_DIGITS = 10


def locate_fold(system: System, u: Any, param: str, dps: int = 40, certify_fold: bool = True,
                classify_fold: bool = True) -> Fold:
    """Locate the fold near ``(system, u)`` in ``param`` to about ``dps - 5`` digits.

    Parameters
    ----------
    system : System
        A square system at a parameter value close to the fold (for example the last point of
        :func:`sagedu.continuation.follow_certified`, or the arclength point where the tangent
        turned); ``u`` its solution there.
    param : str
        The branch's parameter; it becomes an unknown.
    dps : int
        Digits asked for: the Newton runs and the certificate work at ``dps + 10`` (guard
        digits against eq. 2's cancellation at high tension) and stop at a correction of
        ``10^(3 - dps)``.
    certify_fold : bool
        Certify the Moore-Spence solution (Kantorovich, in ball arithmetic).
    classify_fold : bool
        Classify the fold's state (:func:`classify`).

    Returns
    -------
    Fold
        The fold's parameter value with its certified digits, the paper's determinant system's
        value for comparison, and the state there.

    Raises
    ------
    ConvergenceError
        Newton on the Moore-Spence system did not converge: no fold near this point (nothing is
        invented).

    Examples
    --------
    From the point of MARIONET-CRANE's first branch where the arclength tangent turned
    (section III.A.2; :func:`sagedu.paper.first_fold` does this):

    >>> from sagedu.paper import marionet_branches
    >>> _, branches = marionet_branches()  # doctest: +SKIP
    >>> b = branches[0]  # doctest: +SKIP
    >>> k = b.folds[0].index  # doctest: +SKIP
    >>> fold = locate_fold(b.system_at(k), b.points[k].u, "x")  # doctest: +SKIP
    >>> fold.certified, fold.value_string[:14], fold.classification.type  # doctest: +SKIP
    (True, '1.198951043624', 'full IK')

    The parameter must be one of the system's fixed values:

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.systems import ik_system
    >>> ik = ik_system(robots.marionet_crane(), MARIONET_POSE)
    >>> locate_fold(ik, np.ones(18), "L0_1")
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: L0_1 is already an unknown
    """
    t0 = time.perf_counter()
    aug = system.free(param)
    kp = aug.index(param)
    q, L0, Fx, Fz, alpha = system.unpack(np.asarray(u, dtype=float))
    y0 = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=alpha).astype(float)
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    s = aug.unknown_scale(y0)
    Fu = aug.jacobian(y0)[:, ucols] * s[ucols] / aug.equation_scale[:, None]
    v0 = _null_vector(Fu) * s[ucols]
    # float Newton first (cheap), then the digits in mpmath
    ms = MooreSpence(aug, param, y0, v0)
    w0 = ms.pack(y0, v0)
    r = newton(ms, w0, max_iter=40)
    # a float64 residual at rounding level is enough of a start for the mpmath refinement
    # (where forces reach 1e5 N the float corrections stall at ~1e-12, above Newton's tol)
    if not (r.converged or r.residual_norm < _FLOAT_FOLD_RESIDUAL):
        raise ConvergenceError(f"no fold near this point: Newton on the Moore-Spence system "
                               f"failed ({r.message})")
    w = r.u
    ms = MooreSpence(aug, param, ms.split(w)[0], ms.split(w)[1])
    # guard digits: where forces reach 1e5-1e6 N eq. 2 loses ~6 digits to cancellation, and
    # Newton's corrections would stall above a tolerance of 10^(3 - dps) at dps digits
    work = dps + _GUARD_DIGITS
    tol = mpmath.mpf(10) ** (3 - dps)
    with mpmath.workdps(work):
        rm: NewtonResult = newton(ms, MPMATH.asarray(w), dps=work, tol=tol, max_iter=30)
        if not rm.converged:
            raise ConvergenceError(f"the fold could not be refined to {dps} digits: "
                                   f"{rm.message}")
        wm = rm.u
        cert = certify(ms, wm) if certify_fold else None
        y, v = ms.split(wm)
        value = y[kp]
        # the paper's system, from the same start, for comparison
        ds = DeterminantSystem(aug, param, y0)
        rd = newton(ds, MPMATH.asarray(ms.split(w)[0]), dps=work, tol=tol, max_iter=30)
        det_value = rd.u[kp] if rd.converged else mpmath.nan
    if cert is not None and cert.certified:
        radius = cert.radius_of(kp)  # rounded up: a bound
        text, digits = _digits_string(value, radius)
        # both methods must agree to the certified digits
        agree = bool(rd.converged and abs(det_value - value) <= radius + 10.0 ** (5 - dps) *
                     abs(value))
    else:
        radius, text, digits = math.inf, mpmath.nstr(value, 15), 0
        agree = bool(rd.converged and abs(det_value - value) <= 10.0 ** (10 - dps) * abs(value))
    with mpmath.workdps(work):  # the fixed exact lengths and pose at the working precision
        qf, L0f, Fxf, Fzf, af = aug.unpack(y)
    state = {"pose": np.vectorize(float, otypes=[float])(qf),
             "L0": np.vectorize(float, otypes=[float])(L0f),
             "Fx": np.vectorize(float, otypes=[float])(Fxf),
             "Fz": np.vectorize(float, otypes=[float])(Fzf),
             "alpha": np.vectorize(float, otypes=[float])(af)}
    fold = Fold(str(param), value, text, digits, radius,
                bool(cert is not None and cert.certified), cert, det_value, agree, state, aug,
                y, v, None, 0.0, work, ms)
    if classify_fold:
        with mpmath.workdps(dps):
            fold.classification = classify(aug.robot, qf, L0f, Fxf, Fzf, af,
                                           kind=system.kind)
            if cert is not None and cert.certified:
                _prove_fold_ranks(fold, ms, cert)
    fold.seconds = time.perf_counter() - t0
    return fold


def _prove_fold_ranks(fold: Fold, ms: MooreSpence, cert: Certificate) -> None:
    """Turn the fold's rank statements into theorems, on the whole certified enclosure.

    The Moore-Spence certificate proves that a point ``(y*, v*)`` of the enclosure solves
    ``F(y*) = 0, F_u(y*) v* = 0, l . v* = 1``: ``F_u(y*)`` is singular (``v* != 0``). With
    ``alpha`` unknown, ``F_u`` is block triangular, ``[[J_IK, C3], [0, D]]`` with ``D`` the
    diagonal ``dE_alpha / dalpha``; if ``D`` is nonsingular on the enclosure, ``J_IK(y*)`` is
    singular. For an FK system ``F_u`` is ``J_FK`` itself (pose columns in angle rates, an
    invertible change from the twist where ``cos(pitch) != 0``). A certified nonzero
    ``(N - 1)``-minor of ``J_IK`` (``J_FK``) on the whole enclosure then gives corank exactly 1,
    and certified full-rank minors of the other matrices on it make the type (full IK, full
    FK) a theorem about the true fold of the robot as written (``evidence = "proved"``,
    ``confirmed``). Where a proof on the enclosure fails, that rank keeps only the proof at
    the enclosure's centre, said so in ``proofs`` (``"proved_at_point"`` at most), and
    ``confirmed`` stays False.
    """
    import flint

    from sagedu.numbers._backend import get_backend
    from sagedu.solvers._certify import arb_precision

    c = fold.classification
    if c is None:
        return
    ARB = get_backend("arb")
    aug = fold.aug
    n_y = aug.n_unknowns
    bits = max(mpmath.mp.prec, 53) + 32
    with arb_precision(bits):
        r = flint.arb(cert.existence_radius)
        y_box = np.array([flint.arb(ARB.number(cert.center[k]), r * flint.arb(
            float(cert.scale[k]))) for k in range(n_y)], dtype=object)
        try:
            qb, L0b, Fxb, Fzb, ab = aug.unpack(y_box, ARB)
            Jb = aug.jacobian(y_box, ARB)
        except SageduError:
            return
        names, eqs = aug.names, aug.equation_names
        arows = [i for i, e in enumerate(eqs) if e.startswith("E_alpha")]
        acols = [k for k, nm in enumerate(names) if nm.startswith("alpha_")]
        D_ok = bool(arows) and len(arows) == len(acols) and all(
            not ARB.number(Jb[i, j]).contains(0) for i, j in zip(arows, acols, strict=True)) \
            and all(ARB.number(Jb[i, j]).is_zero() for i in arows for j in range(n_y)
                    if j not in acols and names[j] != fold.parameter
                    and not names[j].endswith("_g") and names[j] not in
                    ("roll", "pitch", "yaw"))
    ranks = {"J": c.rank_J, "J_IK": c.rank_J_IK, "J_FK": c.rank_J_FK}
    box = prove_ranks(aug.robot, qb, L0b, Fxb, Fzb, ab, ranks, None, bits=bits)
    N_ik = 3 * aug.robot.n
    # FK: F_u is J_FK with the pose's columns in roll-pitch-yaw rates; J_FK's twist columns
    # differ by the rates-to-twist map, invertible where cos(pitch) != 0
    N_fk = 3 * aug.robot.n + 6
    with arb_precision(bits):
        twist_ok = aug.kind == "FK" and not ARB.number(qb[4]).cos().contains(0)
    ev = dict(c.rank_evidence)
    for k, text in box.items():
        if text.startswith("not proved"):
            # only the proof at the enclosure's centre (a computed point) stands: say so, and
            # keep that point's evidence (at most "proved_at_point")
            c.proofs[k] = (f"{c.proofs.get(k, 'not proved')} (the fold's computed point); "
                           f"on the whole certified enclosure: {text}")
            continue
        if k == "J_FK" and c.rank_J_FK == N_fk - 1 and twist_ok:
            c.proofs[k] = (f"rank = {N_fk - 1} exactly at the fold: singular there (the "
                           "certified Moore-Spence enclosure holds a null vector; cos(pitch) "
                           "!= 0 on it) and " + text + " on the whole enclosure")
            c.notes = [m for m in c.notes if not m.startswith("rank J_FK <=")]
            ev[k] = PROVED
        elif k == "J_IK" and c.rank_J_IK == N_ik - 1 and D_ok:
            c.proofs[k] = (f"rank = {N_ik - 1} exactly at the fold: singular there (the "
                           "certified Moore-Spence enclosure holds a null vector) and "
                           + text + " on the whole enclosure")
            c.notes = [m for m in c.notes if not m.startswith("rank J_IK <=")]
            ev[k] = PROVED
        else:
            c.proofs[k] = text + " on the whole certified enclosure"
            # a full rank is then a theorem about the true fold; a deficiency beyond the
            # corank the certificate gives rests on the SVD
            ev[k] = PROVED if text.startswith("full rank") else NUMERICAL
    c.rank_evidence = ev
    c.evidence = weakest(*ev.values())
    c.confirmed = c.evidence == PROVED
