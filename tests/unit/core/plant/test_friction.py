"""LuGre friction: Stribeck curve, stiction without creep, exact bristle step, damping bound."""

from __future__ import annotations

import copy
import functools
import math
import re
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.friction import FrictionConfig, LuGreFriction, friction_from_mapping

# Canudas de Wit et al. 1995, section 4 (unit mass on a prismatic joint)
FC, FS, VS, SIGMA0, SIGMA1, SIGMA2 = 1.0, 1.5, 1e-3, 1e5, math.sqrt(1e5), 0.4
SRC = "Canudas de Wit et al. 1995"
MAPPING: dict[str, Any] = {
    "coulomb": {"value": FC, "unit": "N", "source": SRC},
    "static": {"value": FS, "unit": "N", "source": SRC},
    "stribeck_velocity": {"value": VS, "unit": "m/s", "source": SRC},
    "viscous": {"value": SIGMA2, "unit": "N*s/m", "source": SRC},
    "bristle_stiffness": {"value": SIGMA0, "unit": "N/m", "source": SRC},
    "bristle_damping": {"value": SIGMA1, "unit": "N*s/m", "source": SRC},
}


def config(n: int) -> FrictionConfig:
    """The paper's parameters for n prismatic actuators."""
    return friction_from_mapping(MAPPING, "robot.friction", n, "N", "m/s", "m")


def stribeck(v: np.ndarray) -> np.ndarray:
    """g(v) = Fc + (Fs - Fc) exp(-(v / vs)^2) [N]."""
    return FC + (FS - FC) * np.exp(-(v / VS) ** 2)


@functools.cache
def pushed_masses() -> dict[str, np.ndarray]:
    """Three unit masses from rest: a step push of 0.5 Fs, a step of 1.2 Fs, and a ramp to
    0.5 Fs over 0.5 s (half a cosine); semi-implicit Euler at 20 us with the exact bristle step."""
    friction = LuGreFriction(config(3))
    h, steps = 2e-5, 100_000
    x, v = np.zeros(3), np.zeros(3)
    out: dict[str, np.ndarray] = {"peak": np.zeros(3)}
    for k in range(1, steps + 1):
        t = k * h
        ramp = 0.5 * (1.0 - math.cos(math.pi * min(t / 0.5, 1.0)))  # no jump in dF/dt
        push = np.array([0.5 * FS, 1.2 * FS, 0.5 * FS * ramp])
        friction.advance(v, h)
        v += h * (push + friction.effort(v))
        x += h * v
        np.maximum(out["peak"], np.abs(x), out=out["peak"])
        if k == steps // 2:
            out["x1"] = x.copy()
    out.update(x2=x, v2=v, z2=friction.bristle.copy())
    return out


def test_steady_state_friction_follows_the_stribeck_curve() -> None:
    """At constant speed the friction settles at -(g(v) sign(v) + sigma2 v)."""
    v = np.array([-0.1, -1e-3, -2e-4, 1e-4, 5e-4, 1e-3, 3e-3, 0.5])
    friction = LuGreFriction(config(v.size))
    friction.advance(v, 10.0)  # exact: one long step lands on the steady bristle state
    expected = -(stribeck(v) * np.sign(v) + SIGMA2 * v)
    assert_allclose(friction.effort(v), expected, rtol=1e-12)


def test_push_below_static_level_holds_without_creep() -> None:
    """A step push of 0.5 Fs deflects the bristles to 0.5 Fs / sigma0, stays in the presliding
    range and does not drift between t = 1 s and 2 s."""
    run = pushed_masses()
    assert_allclose(run["z2"][0], 0.5 * FS / SIGMA0, rtol=1e-9)  # the bristles carry the push
    # the step overshoots and slips a little (x > z), but stays micrometric
    assert run["peak"][0] < 2.0 * FS / SIGMA0
    assert abs(run["x2"][0] - run["x1"][0]) < 1e-12  # [m]
    assert abs(run["v2"][0]) < 1e-12  # [m/s]


def test_slow_push_gives_the_lugre_presliding_displacement() -> None:
    """A smooth quasi-static ramp to 0.5 Fs ends at x = (Fs / sigma0) ln 2, the integral of
    dx = dz / (1 - sigma0 z / Fs) for |v| << vs."""
    run = pushed_masses()
    assert_allclose(run["x2"][2], FS / SIGMA0 * math.log(2.0), rtol=1e-3)
    assert abs(run["x2"][2] - run["x1"][2]) < 1e-12


def test_push_above_static_level_breaks_away_into_viscous_sliding() -> None:
    """Under 1.2 Fs the mass slides: v(2 s) and x(2 s) follow m v' = 1.2 Fs - Fc - sigma2 v."""
    run = pushed_masses()
    terminal = (1.2 * FS - FC) / SIGMA2  # [m/s]
    v2 = terminal * (1.0 - math.exp(-SIGMA2 * 2.0))
    x2 = terminal * (2.0 - (1.0 - math.exp(-SIGMA2 * 2.0)) / SIGMA2)
    assert_allclose(run["v2"][1], v2, rtol=2e-3)
    assert_allclose(run["x2"][1], x2, rtol=2e-3)


def test_advance_matches_a_fine_integration_of_the_bristle_ode() -> None:
    """One exact step equals solve_ivp of dz/dt = v - sigma0 |v| z / g(v), v held, including
    v = 0 (z unchanged) and v near zero (z + v dt)."""
    v = np.array([-2e-3, -3e-4, 0.0, 1e-12, 2e-4, 1e-3, 0.05])
    z0 = np.array([1e-5, -5e-6, 7e-6, -1e-5, 0.0, 1.4e-5, -1.5e-5])
    friction = LuGreFriction(config(v.size))
    friction.bristle[:] = z0
    dt = 3e-3
    friction.advance(v, dt)

    def rhs(_t: float, z: np.ndarray) -> np.ndarray:
        return v - SIGMA0 * np.abs(v) * z / stribeck(v)

    ref = solve_ivp(rhs, (0.0, dt), z0, method="LSODA", rtol=1e-12, atol=1e-18).y[:, -1]
    assert_allclose(friction.bristle, ref, rtol=1e-8, atol=1e-17)
    assert friction.bristle[2] == z0[2]


def test_bristles_stay_within_the_static_deflection() -> None:
    """From z = 0, random velocities and steps never push |z| past Fs / sigma0."""
    rng = np.random.default_rng(3)
    friction = LuGreFriction(config(8))
    worst = 0.0
    for _ in range(2000):
        # |v| << vs and long steps drive z to its largest steady value Fs / sigma0
        friction.advance(rng.normal(0.0, 2e-4, 8), float(rng.uniform(1e-6, 1.0)))
        worst = max(worst, float(np.max(np.abs(friction.bristle))))
    assert worst <= FS / SIGMA0 * (1.0 + 1e-12)
    assert worst > 0.9 * FS / SIGMA0  # the walk did reach the edge


def test_damping_bound_bounds_the_numerical_slope_and_is_tight() -> None:
    """-dF/dv by central differences over |z| <= Fs / sigma0 and a wide velocity grid stays
    below damping_bound() and reaches 80 % of it."""
    z = np.linspace(-FS / SIGMA0, FS / SIGMA0, 41)
    speeds = np.geomspace(1e-7, 1.0, 400)
    v = np.concatenate([-speeds[::-1], speeds])
    zz, vv = (a.ravel() for a in np.meshgrid(z, v))
    friction = LuGreFriction(config(zz.size))
    friction.bristle[:] = zz
    dv = 1e-9
    slope = -(friction.effort(vv + dv).copy() - friction.effort(vv - dv)) / (2.0 * dv)
    bound = friction.damping_bound()
    assert np.all(slope <= bound * (1.0 + 1e-6))
    assert slope.max() >= 0.8 * bound[0]


def test_stiffness_bound_is_the_presliding_mode() -> None:
    """omega = sqrt(sigma0 / J) and the damping rate damping_bound / J."""
    friction = LuGreFriction(config(2))
    omega, rate = friction.stiffness_bound(np.array([1.0, 4.0]))
    assert_allclose(omega, [math.sqrt(SIGMA0), math.sqrt(SIGMA0) / 2.0], rtol=1e-15)
    assert_allclose(rate, friction.damping_bound() / [1.0, 4.0], rtol=1e-15)


def test_effort_returns_a_reused_buffer_and_reset_relaxes() -> None:
    """effort() overwrites one buffer; reset() sets z = 0, so the effort at rest is zero."""
    friction = LuGreFriction(config(2))
    friction.advance(np.array([1e-3, -1e-3]), 1.0)
    first = friction.effort(np.zeros(2))
    assert np.all(first != 0.0)
    friction.reset()
    assert friction.effort(np.zeros(2)) is first
    assert np.all(first == 0.0)


def test_revolute_units_are_accepted_per_actuator() -> None:
    """Revolute units (N*m, rad/s, N*m*s/rad, N*m/rad) and per-actuator lists parse."""
    data = {
        "coulomb": {"value": [0.1, 0.2], "unit": "N*m", "source": SRC},
        "static": {"value": [0.15, 0.2], "unit": "N*m", "source": SRC},
        "stribeck_velocity": {"value": 0.01, "unit": "rad/s", "source": SRC},
        "viscous": {"value": 0.0, "unit": "N*m*s/rad", "source": SRC},
        "bristle_stiffness": {"value": 1e3, "unit": "N*m/rad", "source": SRC},
        "bristle_damping": {"value": 1.0, "unit": "N*m*s/rad", "source": SRC},
    }
    cfg = friction_from_mapping(data, "f", 2, "N*m", "rad/s", "rad")
    assert_allclose(cfg.static, [0.15, 0.2], rtol=0)
    assert_allclose(cfg.viscous, [0.0, 0.0], rtol=0)


@pytest.mark.parametrize(("key", "field", "bad", "message"), [
    ("static", "value", 0.9, "robot.friction.static: must be >= coulomb"),
    ("stribeck_velocity", "value", 0.0, "robot.friction.stribeck_velocity: values must be > 0"),
    ("stribeck_velocity", "value", -1e-3, "robot.friction.stribeck_velocity.value: values must"),
    ("coulomb", "value", 0.0, "robot.friction.coulomb: values must be > 0"),
    ("bristle_stiffness", "value", 0.0, "robot.friction.bristle_stiffness: values must be > 0"),
    ("viscous", "value", -0.1, "robot.friction.viscous.value: values must be >= 0"),
    ("bristle_damping", "value", float("nan"), "robot.friction.bristle_damping.value: values"),
    ("viscous", "unit", "N*s/rad", "robot.friction.viscous.unit: expected 'N*s/m'"),
    ("coulomb", "source", " ", "robot.friction.coulomb.source"),
    ("static", "value", [1.5, 1.5, 1.5], "robot.friction.static.value: expected 1 or 2 values"),
])
def test_bad_parameters_are_refused(key: str, field: str, bad: Any, message: str) -> None:
    """Inverted Fs < Fc, non-positive vs/Fc/sigma0, negative or NaN values, a wrong unit, a
    blank source and a wrong length raise ConfigError naming the field."""
    data = copy.deepcopy(MAPPING)
    data[key][field] = bad
    with pytest.raises(ConfigError, match=re.escape(message)):
        friction_from_mapping(data, "robot.friction", 2, "N", "m/s", "m")


def test_missing_parameter_is_refused() -> None:
    """A missing bristle_damping entry raises ConfigError naming it."""
    data = {k: v for k, v in MAPPING.items() if k != "bristle_damping"}
    with pytest.raises(ConfigError, match=r"robot\.friction\.bristle_damping: missing"):
        friction_from_mapping(data, "robot.friction", 2, "N", "m/s", "m")


def test_non_positive_step_is_refused() -> None:
    """advance with dt <= 0 raises ConfigError."""
    with pytest.raises(ConfigError, match="friction step"):
        LuGreFriction(config(2)).advance(np.zeros(2), 0.0)


# -- position- and direction-dependent Coulomb level (seed 003's table) -------------------------
TABLE_SRC = "seed 003 section 2 (motor 1 table, q read in deg)"
TABLE: dict[str, Any] = {
    "coulomb_positive": {"value": 0.15, "unit": "N*m", "source": TABLE_SRC},
    "coulomb_negative": {"value": 0.10, "unit": "N*m", "source": TABLE_SRC},
    "coulomb_slope_positive": {"value": 0.11312, "unit": "N*m/rad", "source": TABLE_SRC},
    "coulomb_slope_negative": {"value": -0.12851, "unit": "N*m/rad", "source": TABLE_SRC},
    "coulomb_position_offset": {"value": 0.4, "unit": "rad", "source": SRC},
    "coulomb_min": {"value": 0.02, "unit": "N*m", "source": SRC},
    "coulomb_max": {"value": 0.2, "unit": "N*m", "source": SRC},
    "static_excess": {"value": 0.05, "unit": "N*m", "source": SRC},
    "stribeck_velocity": {"value": 0.01, "unit": "rad/s", "source": SRC},
    "viscous": {"value": 0.02, "unit": "N*m*s/rad", "source": SRC},
    "bristle_stiffness": {"value": 1.0e4, "unit": "N*m/rad", "source": SRC},
    "bristle_damping": {"value": 2.0, "unit": "N*m*s/rad", "source": SRC},
}


def table_friction(**changes: Any) -> LuGreFriction:
    """One revolute joint with the table above (entries replaced by ``changes``)."""
    data = {**copy.deepcopy(TABLE), **changes}
    return LuGreFriction(friction_from_mapping(data, "h4.friction", 1, "N*m", "rad/s", "rad"))


def sliding_effort(friction: LuGreFriction, q: float, v: float) -> float:
    """Friction effort after 2 s of steady sliding at v (bristles converged) at position q."""
    friction.reset()
    friction.set_position(np.array([q]))
    speed = np.array([v])
    for _ in range(2000):
        friction.advance(speed, 1e-3)
    return float(friction.effort(speed)[0])


@pytest.mark.parametrize(("q", "v"), [(0.4, 0.5), (0.4, -0.5), (0.9, 0.5), (0.9, -0.5),
                                      (-0.3, 0.5), (1.5, -0.5)])
def test_table_level_depends_on_position_and_direction(q: float, v: float) -> None:
    """Steady sliding gives -(sign v) clip(c_dir + s_dir (q - q0), min, max) - sigma2 v."""
    branch = ("positive" if v > 0 else "negative")
    level = TABLE[f"coulomb_{branch}"]["value"] + TABLE[f"coulomb_slope_{branch}"]["value"] * (
        q - 0.4)
    level = min(max(level, 0.02), 0.2)
    expected = -math.copysign(level, v) - 0.02 * v
    assert_allclose(sliding_effort(table_friction(), q, v), expected, rtol=1e-9)


def test_table_effort_is_continuous_through_zero_velocity() -> None:
    """With the bristle state fixed, F(v) tends to the same value from both sides of v = 0
    although the two branches' levels differ (the level only scales the rate |v| / g)."""
    friction = table_friction()
    friction.set_position(np.array([0.9]))
    friction.bristle[:] = 1e-5
    left = float(friction.effort(np.array([-1e-9]))[0])
    right = float(friction.effort(np.array([1e-9]))[0])
    assert_allclose(left, right, atol=1e-7)


def test_table_holds_a_load_below_its_level_without_creep() -> None:
    """A torque of half the floor-plus-excess level on a 0.01 kg m^2 joint is held: the
    joint moves less than the presliding deflection (Fs / sigma0) and comes to rest."""
    friction = table_friction()
    h, v, x = 1e-5, np.zeros(1), 0.0
    push = 0.5 * (0.02 + 0.05)
    for _ in range(100_000):
        friction.set_position(np.array([0.4 + x]))
        friction.advance(v, h)
        v += h * (push + friction.effort(v)) / 0.01
        x += h * float(v[0])
    assert abs(x) < 0.2 / 1.0e4 and abs(float(v[0])) < 1e-6


def test_set_position_without_a_table_changes_nothing() -> None:
    """The plain LuGre model ignores set_position (existing behaviour kept)."""
    friction = LuGreFriction(config(2))
    friction.bristle[:] = 3e-6
    before = friction.effort(np.array([1e-3, -2e-3])).copy()
    friction.set_position(np.array([5.0, -5.0]))
    assert_allclose(friction.effort(np.array([1e-3, -2e-3])), before, rtol=0, atol=0)


def test_table_damping_bound_uses_the_ceiling() -> None:
    """The bound is sigma2 + sigma1 (1 + (max + excess) (1/min + 2/e excess/min^2))."""
    slope = 1 / 0.02 + 2 / math.e * 0.05 / 0.02 ** 2
    assert_allclose(table_friction().damping_bound(), [0.02 + 2.0 * (1 + 0.25 * slope)],
                    rtol=1e-12)


@pytest.mark.parametrize(("changes", "message"), [
    ({"coulomb": {"value": 0.1, "unit": "N*m", "source": SRC}}, "coulomb: not allowed"),
    ({"coulomb_min": {"value": 0.0, "unit": "N*m", "source": SRC}}, "coulomb_min"),
    ({"coulomb_max": {"value": 0.01, "unit": "N*m", "source": SRC}}, "coulomb_max"),
    ({"static_excess": {"value": -0.1, "unit": "N*m", "source": SRC}}, "static_excess"),
    ({"coulomb_slope_positive": {"value": 0.1, "unit": "N*m", "source": SRC}},
     "coulomb_slope_positive.unit")])
def test_bad_table_parameters_are_refused(changes: dict[str, Any], message: str) -> None:
    """Each malformed table entry is refused naming its field."""
    with pytest.raises(ConfigError, match=re.escape(message)):
        table_friction(**changes)
