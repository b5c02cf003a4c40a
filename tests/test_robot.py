"""Robots: the paper's presets, robot files (TOML/JSON) and input validation."""

from __future__ import annotations

import json
import math

import mpmath
import numpy as np
import pytest
from conftest import random_robot, to_mp

import sagedu
import sagedu.model.robots as presets
from sagedu import InvalidInputError, InvalidRobotError, Robot, UnknownPresetError

# ----------------------------------------------------------------------------- presets

# paper Table I, cm, "ordered by row": two cables per row
TABLE_I_A = [(-325.9, -47.5, 882.6), (942.1, -348.2, 1155.5), (953.8, 379.7, 1153.3),
             (557.0, 2041.4, 870.4), (-250.5, 1681.0, 864.9), (-334.2, 942.1, 878.8)]
TABLE_I_B = [(-10, -93, -3), (10, -93, -3), (27, 50, -7), (27, 50, -7), (-27, 50, -7),
             (-27, 50, -7)]
# paper Table II, m, two cables per row
TABLE_II_A = [(-7.175, -5.244, 5.462), (-7.316, -5.1, 5.47), (-7.3, 5.2, 5.476),
              (-7.161, 5.3, 5.485), (7.182, 5.3, 5.488), (7.323, 5.2, 5.499),
              (7.3, -5.1, 5.489), (7.161, -5.27, 5.497)]
TABLE_II_B = [(0.5, -0.492, 0), (-0.5, 0.35, 0.997), (-0.5032, -0.2699, 0),
              (-0.50321, 0.49283, 0), (0.4960, 0.35562, 0.99954), (0.49964, -0.34028, 0.99918),
              (0.5020, 0.2749, -0.00062), (-0.50454, -0.34629, 0.99752)]


def test_marionet_crane_preset_is_table_I():
    r = presets.marionet_crane()
    assert r.n == 6
    np.testing.assert_array_equal(r.A[0], [-3.259, -0.475, 8.826])
    np.testing.assert_allclose(r.A, np.array(TABLE_I_A) / 100, rtol=1e-15)
    np.testing.assert_allclose(r.B, np.array(TABLE_I_B) / 100, rtol=1e-15)
    np.testing.assert_array_equal(r.EA, np.full(6, 4e5 * math.pi))
    np.testing.assert_array_equal(r.mu, np.full(6, 0.079))
    assert r.mass == 100.0 and r.max_length == 25.0 and r.g == 9.81 and r.suspended
    np.testing.assert_array_equal(r.center_of_mass, 0)
    assert r.weight == pytest.approx(981.0)
    assert presets.preset("marionet-crane").name == r.name == "marionet-crane"


def test_cogiro_preset_is_table_II():
    r = presets.cogiro()
    assert r.n == 8
    np.testing.assert_array_equal(r.A, np.array(TABLE_II_A))
    np.testing.assert_array_equal(r.B, np.array(TABLE_II_B))
    assert r.suspended and r.mass > 0 and np.all(r.EA > 0) and np.all(r.mu > 0)


def test_symmetric_six_parameters_and_shipped_file():
    """Anchors on a horizontal circle of radius ``radius_A`` at ``height_A``, attachments on a
    circle of radius ``radius_B`` turned by ``phase_B``; the shipped file equals the
    defaults (to 1 ulp: the file stores the same floats)."""
    r = presets.symmetric_six(radius_A=6.0, radius_B=0.4, height_A=9.0, phase_B=0.2,
                              mass=50.0, EA=1e6, mu=0.1)
    k = np.arange(6)
    ta = 2 * np.pi * k / 6
    np.testing.assert_allclose(r.A, np.stack([6 * np.cos(ta), 6 * np.sin(ta), np.full(6, 9.0)],
                                             axis=1), atol=1e-14)
    np.testing.assert_allclose(r.B, np.stack([0.4 * np.cos(ta + 0.2), 0.4 * np.sin(ta + 0.2),
                                              np.zeros(6)], axis=1), atol=1e-15)
    assert r.mass == 50.0 and np.all(r.EA == 1e6) and np.all(r.mu == 0.1)
    d = presets.symmetric_six()
    np.testing.assert_allclose(np.linalg.norm(d.A[:, :2], axis=1), 5.0, rtol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(d.B[:, :2], axis=1), 0.5, rtol=1e-15)
    shipped = presets.preset("symmetric-six")
    f = Robot.from_file(sagedu.__path__[0] + "/data/symmetric-six.toml")
    for other in (shipped, f):
        np.testing.assert_array_equal(other.A, d.A)
        np.testing.assert_array_equal(other.B, d.B)
        np.testing.assert_array_equal(other.EA, d.EA)
        np.testing.assert_array_equal(other.mu, d.mu)
        assert (other.mass, other.g, other.max_length, other.suspended) == (
            d.mass, d.g, d.max_length, d.suspended)
        np.testing.assert_array_equal(other.center_of_mass, d.center_of_mass)


@pytest.mark.parametrize("name", ["marionet-crane", "MARIONET_CRANE", " cogiro ",
                                  "symmetric_six"])
def test_preset_names_are_normalised(name):
    assert presets.preset(name).n in (6, 8)
    assert presets.load(name).n in (6, 8)


def test_unknown_preset_raises_unknown_preset_error():
    with pytest.raises(UnknownPresetError, match="nope"):
        presets.preset("nope")
    with pytest.raises(UnknownPresetError, match="nope"):
        presets.load("nope")
    assert issubclass(UnknownPresetError, InvalidRobotError)


# ----------------------------------------------------------------------------- round trips


def same_robot(a, b):
    np.testing.assert_array_equal(a.A, b.A)
    np.testing.assert_array_equal(a.B, b.B)
    np.testing.assert_array_equal(a.EA, b.EA)
    np.testing.assert_array_equal(a.mu, b.mu)
    np.testing.assert_array_equal(a.center_of_mass, b.center_of_mass)
    assert (a.name, a.mass, a.g, a.max_length, a.suspended, a.description) == (
        b.name, b.mass, b.g, b.max_length, b.suspended, b.description)


ROUND_TRIP_ROBOTS = {
    "marionet-crane": presets.marionet_crane,
    "cogiro": presets.cogiro,
    "symmetric-six": presets.symmetric_six,
    "random": lambda: random_robot(np.random.default_rng(3), 5),
}


@pytest.mark.parametrize("which", list(ROUND_TRIP_ROBOTS))
def test_toml_round_trip_is_exact(which, tmp_path):
    """``to_toml`` -> file -> ``from_file`` gives back the same robot, every float bit for bit
    (``repr`` of a float is exact)."""
    r = ROUND_TRIP_ROBOTS[which]()
    p = tmp_path / "robot.toml"
    p.write_text(r.to_toml())
    same_robot(Robot.from_file(p), r)
    same_robot(presets.load(str(p)), r)


@pytest.mark.parametrize("which", list(ROUND_TRIP_ROBOTS))
def test_json_round_trip_is_exact(which, tmp_path):
    r = ROUND_TRIP_ROBOTS[which]()
    p = tmp_path / "robot.json"
    p.write_text(json.dumps(r.to_dict()))
    same_robot(Robot.from_file(p), r)
    same_robot(Robot.from_dict(r.to_dict()), r)


def test_describe_lists_every_cable():
    r = presets.cogiro()
    text = r.describe()
    assert "8 cables" in text and len(text.splitlines()) >= 8 + 4


# ----------------------------------------------------------------------------- invalid files


def good_dict():
    return {
        "name": "test",
        "platform": {"mass": 10.0},
        "cable": {"EA": 1e5, "mu": 0.1},
        "cables": [{"A": [5.0, 0.0, 8.0], "B": [0.5, 0.0, 0.0]},
                   {"A": [-2.5, 4.3, 8.0], "B": [-0.25, 0.43, 0.0]},
                   {"A": [-2.5, -4.3, 8.0], "B": [-0.25, -0.43, 0.0]}],
    }


def mutate(path, value):
    d = good_dict()
    target = d
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


INVALID = [
    # (id, dict, message pattern)
    ("A-two-numbers", mutate(["cables", 0, "A"], [1.0, 2.0]), r"cable 1.*A.*3 numbers"),
    ("B-four-numbers", mutate(["cables", 1, "B"], [1.0, 2.0, 3.0, 4.0]), r"cable 2.*B"),
    ("A-not-numbers", mutate(["cables", 0, "A"], ["a", 0, 1]), r"cable 1.*A"),
    ("A-missing", mutate(["cables", 2, "A"], KeyError), r"cable 3.*A"),
    ("two-cables", mutate(["cables"], good_dict()["cables"][:2]), r"at least 3 cables"),
    ("no-cables", mutate(["cables"], []), r"cables"),
    ("EA-missing", mutate(["cable", "EA"], KeyError), r"EA"),
    ("EA-zero", mutate(["cable", "EA"], 0.0), r"EA"),
    ("EA-negative-per-cable", mutate(["cables", 1, "EA"], -1.0), r"cable 2.*EA"),
    ("mu-missing", mutate(["cable", "mu"], KeyError), r"mu"),
    ("mu-negative", mutate(["cable", "mu"], -0.1), r"mu"),
    ("mu-string", mutate(["cable", "mu"], "0.1"), r"mu"),
    ("mass-missing", mutate(["platform", "mass"], KeyError), r"mass"),
    ("mass-zero", mutate(["platform", "mass"], 0), r"mass"),
    ("mass-negative", mutate(["platform", "mass"], -5.0), r"mass"),
    ("mass-nan", mutate(["platform", "mass"], math.nan), r"mass"),
    ("EA-nan", mutate(["cable", "EA"], math.nan), r"EA"),
    ("A-nan", mutate(["cables", 0, "A"], [math.nan, 0.0, 8.0]), r"cable 1.*A"),
    ("A-inf", mutate(["cables", 0, "A"], [0.0, 0.0, math.inf]), r"cable 1.*A"),
    ("g-negative", mutate(["g"], -9.81), r"\bg\b"),
    ("max-length-zero", mutate(["cable", "max_length"], 0.0), r"max_length"),
    ("unknown-top-key", mutate(["colour"], "red"), r"unknown.*colour"),
    ("unknown-cable-key", mutate(["cables", 0, "spring"], 1.0), r"cable 1.*unknown.*spring"),
    ("unknown-platform-key", mutate(["platform", "inertia"], 1.0), r"unknown.*inertia"),
    ("unknown-defaults-key", mutate(["cable", "E"], 1.0), r"unknown.*\bE\b"),
    ("no-platform", mutate(["platform"], KeyError), r"platform"),
    ("anchor-below-platform", mutate(["cables", 1, "A"], [-2.5, 4.3, -1.0]),
     r"A2.*not above"),
    ("center-of-mass-shape", mutate(["platform", "center_of_mass"], [0.0, 0.0]),
     r"center_of_mass"),
]


@pytest.mark.parametrize(("data", "pattern"), [(d, p) for _, d, p in INVALID],
                         ids=[i for i, _, _ in INVALID])
def test_invalid_robot_dicts_raise_naming_the_problem(data, pattern):
    with pytest.raises(InvalidRobotError, match=pattern):
        Robot.from_dict(data)


@pytest.mark.parametrize(("data", "pattern"), [(d, p) for _, d, p in INVALID],
                         ids=[i for i, _, _ in INVALID])
def test_invalid_json_files_raise_naming_the_problem(data, pattern, tmp_path):
    """The same mistakes in JSON files (NaN and Infinity written as JSON allows them)."""
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    with pytest.raises(InvalidRobotError, match=pattern):
        Robot.from_file(p)
    with pytest.raises(InvalidRobotError, match="bad.json"):
        Robot.from_file(p)


def toml_text(d):
    """A minimal TOML writer for the robot dictionaries of these tests (tomllib only reads).
    Floats use ``repr`` (exact) and TOML's own ``nan`` / ``inf`` literals."""

    def value(v):
        if isinstance(v, bool):
            return str(v).lower()
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else
                                                 "-inf" if v == -math.inf else repr(v))
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return json.dumps(v)
        return "[" + ", ".join(value(x) for x in v) + "]"

    lines = [f"{k} = {value(v)}" for k, v in d.items() if not isinstance(v, (dict, list))
             or (isinstance(v, list) and not any(isinstance(x, dict) for x in v) and v)]
    for k, v in d.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and any(isinstance(x, dict) for x in v):
            for item in v:
                lines += ["", f"[[{k}]]"] + [f"{kk} = {value(vv)}" for kk, vv in item.items()]
        elif isinstance(v, list) and not v:
            lines.append(f"{k} = []")
    return "\n".join(lines) + "\n"


def test_toml_writer_of_the_tests_round_trips():
    import tomllib

    assert tomllib.loads(toml_text(good_dict())) == good_dict()


@pytest.mark.parametrize(("data", "pattern"), [(d, p) for _, d, p in INVALID],
                         ids=[i for i, _, _ in INVALID])
def test_invalid_toml_files_raise_naming_the_problem(data, pattern, tmp_path):
    """The same mistakes in TOML files (TOML has ``nan`` and ``inf`` literals)."""
    p = tmp_path / "bad.toml"
    p.write_text(toml_text(data))
    with pytest.raises(InvalidRobotError, match=pattern):
        Robot.from_file(p)


def test_json_nan_literal_is_rejected(tmp_path):
    text = json.dumps(good_dict()).replace('"mass": 10.0', '"mass": NaN')
    assert "NaN" in text
    p = tmp_path / "nan.json"
    p.write_text(text)
    with pytest.raises(InvalidRobotError, match="mass"):
        Robot.from_file(p)


def test_suspended_false_allows_low_anchors():
    d = mutate(["cables", 1, "A"], [-2.5, 4.3, -1.0])
    d["suspended"] = False
    assert Robot.from_dict(d).n == 3


@pytest.mark.parametrize("text", [
    "name = \n",
    "[platform\nmass = 1\n",
    "name = 'x'\nname = 'y'\n",
    "\xff\xfe",
])
def test_malformed_toml_raises_invalid_robot_error(text, tmp_path):
    p = tmp_path / "bad.toml"
    p.write_bytes(text.encode("latin-1"))
    with pytest.raises(InvalidRobotError, match="bad.toml"):
        Robot.from_file(p)


def test_malformed_json_raises_invalid_robot_error(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{"name": "x", ')
    with pytest.raises(InvalidRobotError, match="bad.json"):
        Robot.from_file(p)
    p.write_text("[1, 2, 3]")
    with pytest.raises(InvalidRobotError, match="table"):
        Robot.from_file(p)


def test_missing_file_raises_invalid_robot_error(tmp_path):
    with pytest.raises(InvalidRobotError, match="nothere.toml"):
        Robot.from_file(tmp_path / "nothere.toml")
    with pytest.raises(InvalidRobotError, match="nothere.json"):
        presets.load(str(tmp_path / "nothere.json"))


@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"A": np.zeros((4, 2))}, r"\bA\b.*shape"),
    ({"B": np.zeros((3, 3))}, r"4 anchors.*3 attachment"),
    ({"EA": [1e5, 1e5]}, r"EA"),
    ({"mu": [0.1, 0.1, 0.0, 0.1]}, r"mu"),
    ({"mass": -1.0}, r"mass"),
    ({"mass": math.inf}, r"mass"),
    ({"A": np.full((4, 3), math.nan)}, r"\bA\b.*non-finite"),
    ({"center_of_mass": [0.0, math.nan, 0.0]}, r"center_of_mass"),
])
def test_robot_constructor_validates(kwargs, pattern):
    base = dict(name="t", A=np.array([[5, 0, 8], [0, 5, 8], [-5, 0, 8], [0, -5, 8.0]]),
                B=np.zeros((4, 3)), EA=1e5, mu=0.1, mass=10.0)
    base.update(kwargs)
    with pytest.raises(InvalidRobotError, match=pattern):
        Robot(**base)


# ----------------------------------------------------------------------------- kinematic input


def marionet_state():
    r = presets.marionet_crane()
    q = np.array([1.196, 11.83, 2.0, 0.0, 0.0, 0.0])
    return r, q, np.full(6, 10.0), np.full(6, 100.0), np.full(6, -50.0)


def test_ik_residual_with_attachment_above_an_anchor_raises():
    """The Irvine frame of eq. 2 assumes B below A (paper section II): a pose putting an
    attachment above its anchor must be refused, not evaluated."""
    r, q, L0, Fx, Fz = marionet_state()
    with pytest.raises(InvalidInputError, match="B"):
        sagedu.ik_residual(r, np.array([1.196, 11.83, 9.0, 0, 0, 0]), L0, Fx, Fz)
    with mpmath.workdps(20), pytest.raises(InvalidInputError):
        sagedu.ik_residual(r, to_mp([1.196, 11.83, 9.0, 0, 0, 0]), L0, Fx, Fz)
    with pytest.raises(InvalidInputError):
        sagedu.fk_residual(r, L0, np.array([1.196, 11.83, 20.0, 0, 0, 0]), Fx, Fz,
                           np.zeros(6))


KINEMATIC_CALLS = {
    "ik_residual": lambda r, q, L0, Fx, Fz: sagedu.ik_residual(r, q, L0, Fx, Fz),
    "ik_jacobian": lambda r, q, L0, Fx, Fz: sagedu.ik_jacobian(r, q, L0, Fx, Fz),
    # tau, beta given in the Fx, Fz slots: the same mistakes apply to them
    "ik_residual_tau_beta": lambda r, q, L0, tau, beta: sagedu.ik_residual_tau_beta(
        r, q, L0, tau, beta),
    "ik_jacobian_tau_beta": lambda r, q, L0, tau, beta: sagedu.ik_jacobian_tau_beta(
        r, q, L0, tau, beta),
    "fk_residual": lambda r, q, L0, Fx, Fz: sagedu.fk_residual(r, L0, q, Fx, Fz,
                                                               sagedu.cable_angles(r, q)),
    "fk_jacobian": lambda r, q, L0, Fx, Fz: sagedu.fk_jacobian(r, L0, q, Fx, Fz,
                                                               sagedu.cable_angles(r, q)),
    "kinematic_blocks": lambda r, q, L0, Fx, Fz: sagedu.kinematic_blocks(r, q, L0, Fx, Fz),
}
BAD_ARRAYS = [
    ("L0", "short", np.full(5, 10.0)),
    ("L0", "long", np.full(7, 10.0)),
    ("L0", "2d", np.full((6, 1), 10.0)),
    ("L0", "nan", np.array([10.0, 10, math.nan, 10, 10, 10])),
    ("L0", "inf", np.array([10.0, 10, math.inf, 10, 10, 10])),
    ("L0", "zero", np.array([10.0, 10, 0.0, 10, 10, 10])),
    ("Fx", "short", np.full(5, 100.0)),
    ("Fx", "nan", np.array([100.0, math.nan, 100, 100, 100, 100])),
    ("Fx", "negative", np.array([100.0, -1.0, 100, 100, 100, 100])),
    ("Fz", "long", np.full(7, -50.0)),
    ("Fz", "inf", np.array([-50.0, -50, -50, -math.inf, -50, -50])),
    ("Fz", "scalar", -50.0),
    ("q", "nan", np.array([1.196, math.nan, 2.0, 0, 0, 0])),
    ("q", "inf-angle", np.array([1.196, 11.83, 2.0, 0, math.inf, 0])),
    ("q", "-inf-z", np.array([1.196, 11.83, -math.inf, 0, 0, 0])),
    ("q", "five", np.array([1.196, 11.83, 2.0, 0, 0])),
]


@pytest.mark.parametrize("backend", ["float", "mpmath"])
@pytest.mark.parametrize(("arg", "what", "value"), BAD_ARRAYS,
                         ids=[f"{a}-{w}" for a, w, _ in BAD_ARRAYS])
@pytest.mark.parametrize("call", list(KINEMATIC_CALLS))
def test_kinematics_reject_bad_arrays(call, arg, what, value, backend):
    """Wrong lengths and non-finite values are refused with InvalidInputError, in float64 and
    in mpmath, by every residual and Jacobian: never a NaN or inf result. (Where the ``tau,
    beta`` functions get ``tau, beta`` in the ``Fx, Fz`` slots, the same mistakes apply.)"""
    r, q, L0, Fx, Fz = marionet_state()
    args = {"q": q, "L0": L0, "Fx": Fx, "Fz": Fz}
    args[arg] = value
    with mpmath.workdps(20):
        if backend == "mpmath":
            args = {k: (to_mp(v) if np.ndim(v) else mpmath.mpf(v)) for k, v in args.items()}
        with pytest.raises(InvalidInputError):
            out = KINEMATIC_CALLS[call](r, args["q"], args["L0"], args["Fx"], args["Fz"])
            first = next(iter(out.values())) if isinstance(out, dict) else out
            pytest.fail(f"returned a result instead of raising, e.g. {np.ravel(first)[:2]}")


def test_wrench_matrix_rejects_zero_force_and_bad_arrays():
    r, q, L0, Fx, Fz = marionet_state()
    with pytest.raises(InvalidInputError):
        sagedu.wrench_matrix(r, q, np.zeros(6), np.zeros(6))
    with pytest.raises(InvalidInputError, match="Fx"):
        sagedu.wrench_matrix(r, q, Fx[:5], Fz)
    with pytest.raises(InvalidInputError, match="Fz"):
        sagedu.wrench_matrix(r, q, Fx, np.full(6, math.nan))


def test_fk_rejects_bad_alpha():
    r, q, L0, Fx, Fz = marionet_state()
    with pytest.raises(InvalidInputError, match="alpha"):
        sagedu.fk_residual(r, L0, q, Fx, Fz, np.zeros(5))
    with pytest.raises(InvalidInputError, match="alpha"):
        sagedu.fk_jacobian(r, L0, q, Fx, Fz, np.full(6, math.nan))
    with pytest.raises(InvalidInputError, match="wrt"):
        sagedu.fk_jacobian(r, L0, q, Fx, Fz, np.zeros(6), wrt="velocity")
