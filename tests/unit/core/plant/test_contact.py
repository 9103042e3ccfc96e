"""Hunt-Crossley sphere contact: static stiffness, dissipation in a bounce, friction, checks."""

from __future__ import annotations

import copy
import math
import re
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.contact import (
    ContactLimitError,
    SphereContact,
    contact_from_mapping,
)

SRC = "test"
K, D, R, RT = 1.0e5, 20.0, 0.15, 0.003
MAPPING: dict[str, Any] = {
    "type": "sphere", "body": "table", "tool": "tool",
    "centre": {"value": [0.0, 0.0, -0.02755], "unit": "m", "source": SRC},
    "radius": {"value": R, "unit": "m", "source": SRC},
    "tool_radius": {"value": RT, "unit": "m", "source": SRC},
    "stiffness": {"value": K, "unit": "N/m", "source": SRC},
    "damping": {"value": D, "unit": "s/m", "source": SRC},
    "safety_limit": {"value": 500.0, "unit": "N", "source": SRC},
}


def contact(**changes: Any) -> SphereContact:
    """The mapping above with ``changes`` applied."""
    data = {**copy.deepcopy(MAPPING), **changes}
    return SphereContact(contact_from_mapping(data, "h4.plant.environment.contacts[0]"))


def test_static_penetration_gives_k_delta_along_the_normal() -> None:
    """At rest with penetration delta, f = k delta n (n outward at the tip)."""
    law = contact()
    n = np.array([0.3, -0.2, 0.9])
    n /= np.linalg.norm(n)
    for delta in (1e-6, 1e-4, 2e-3):
        f = law.force((R + RT - delta) * n, np.zeros(3))
        assert_allclose(f, K * delta * n, rtol=1e-9)  # (R + r_t - delta) rounds at 1e-17 m
        assert_allclose(law.point, R * n, rtol=1e-12)


def test_known_push_settles_at_f_equal_k_delta() -> None:
    """A 1.5 kg tip pushed onto the sphere by 80 N comes to rest at delta = 80 / k, where the
    contact force balances the push (semi-implicit Euler, 10 us, 0.3 s)."""
    law = contact()
    n = np.array([0.0, 0.0, 1.0])
    mass, push, h = 1.5, 80.0, 1e-5
    x, v = R + RT + 1e-4, 0.0  # height of the tip centre above the sphere centre
    for _ in range(30_000):
        f = law.force(x * n, v * n)[2]
        v += h * (f - push) / mass
        x += h * v
    assert_allclose(R + RT - x, push / K, rtol=1e-6)
    assert_allclose(law.force(x * n, np.zeros(3))[2], push, rtol=1e-6)


def bounce(law: SphereContact, v0: float, mass: float = 1.5, h: float = 1e-6
           ) -> tuple[np.ndarray, float]:
    """A free tip falling on the sphere top at v0 [m/s], RK4 at h: energy samples, exit speed."""
    n = np.array([0.0, 0.0, 1.0])

    def rate(state: np.ndarray) -> np.ndarray:
        return np.array([state[1], law.force(state[0] * n, state[1] * n)[2] / mass])

    state = np.array([R + RT, -v0])
    energies = []
    while state[0] <= R + RT + 1e-12 or state[1] < 0.0:
        k1 = rate(state)
        k2 = rate(state + 0.5 * h * k1)
        k3 = rate(state + 0.5 * h * k2)
        k4 = rate(state + h * k3)
        state = state + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        energies.append(0.5 * mass * state[1] ** 2 + law.potential_energy(state[0] * n))
    return np.array(energies), float(state[1])


@pytest.mark.parametrize("damping", [0.0, 20.0, 400.0])
def test_bounce_dissipates_and_never_creates_energy(damping: float) -> None:
    """Kinetic + contact energy never rises during a bounce (to RK4's 1e-9 relative error);
    with d > 0 the tip leaves slower than it came (Hunt-Crossley restitution, clip included:
    d = 400 s/m clips the force while separating)."""
    v0 = 0.05
    energies, v_out = bounce(contact(damping={"value": damping, "unit": "s/m",
                                              "source": SRC}), v0)
    e0 = 0.5 * 1.5 * v0 ** 2
    assert np.all(np.diff(energies) <= 1e-9 * e0)
    if damping == 0.0:
        assert_allclose(v_out, v0, rtol=1e-6)
    else:
        assert 0.0 < v_out < v0 * (1.0 - 0.3 * damping * v0 / (1.0 + damping * v0))


def test_no_force_outside_contact_or_while_separating_fast() -> None:
    """f = 0 outside the sphere, and the Hunt-Crossley force is clipped at zero (never pulls)."""
    law = contact()
    n = np.array([0.0, 1.0, 0.0])
    assert_allclose(law.force((R + RT + 1e-6) * n, -n), 0.0, atol=0.0)
    assert_allclose(law.force((R + RT - 1e-3) * n, (1.0 / D + 0.01) * n), 0.0, atol=0.0)
    assert law.force((R + RT - 1e-3) * n, (1.0 / D - 0.01) * n)[1] > 0.0


def test_friction_opposes_slip_and_is_bounded_by_mu_fn() -> None:
    """The tangential force opposes the slip, |f_t| < mu f_n, tends to mu f_n well above
    v_eps, and f . v <= 0 for the tangential part."""
    law = contact(friction={"value": 0.3, "unit": "1", "source": SRC},
                  friction_velocity={"value": 1e-3, "unit": "m/s", "source": SRC})
    n = np.array([0.0, 0.0, 1.0])
    slip = np.array([0.05, -0.02, 0.0])
    f = law.force((R + RT - 1e-3) * n, slip).copy()
    fn, ft = f[2], f[:2]
    assert_allclose(fn, K * 1e-3, rtol=1e-12)
    assert np.dot(ft, slip[:2]) < 0.0
    assert_allclose(np.cross(np.append(ft, 0.0), slip), 0.0, atol=1e-12)
    speed = np.linalg.norm(slip)
    assert_allclose(np.linalg.norm(ft), 0.3 * fn * speed / math.hypot(speed, 1e-3), rtol=1e-12)


def test_start_inside_the_obstacle_is_refused() -> None:
    """check_start names the centre and the penetration in mm."""
    law = contact()
    with pytest.raises(ConfigError, match=r"contacts\[0\]\.centre: .* by 2 mm"):
        law.check_start(np.array([0.0, 0.0, R + RT - 0.002]),
                        "h4.plant.environment.contacts[0]")
    law.check_start(np.array([0.0, 0.0, R + RT + 1e-9]), "h4.plant.environment.contacts[0]")


def test_safety_limit_stops_once_and_restarts_the_peak() -> None:
    """A force above the limit raises at the next check; the peak then restarts."""
    law = contact()
    n = np.array([1.0, 0.0, 0.0])
    law.force((R + RT - 0.006) * n, np.zeros(3))  # 600 N > 500 N
    with pytest.raises(ContactLimitError, match=r"600 N .* 500 N"):
        law.check_limit()
    law.check_limit()


@pytest.mark.parametrize(("key", "value", "message"), [
    ("stiffness", {"value": 0.0, "unit": "N/m", "source": SRC}, "stiffness: must be > 0"),
    ("stiffness", {"value": -1.0, "unit": "N/m", "source": SRC}, "stiffness: must be > 0"),
    ("radius", {"value": 0.0, "unit": "m", "source": SRC}, "radius: must be > 0"),
    ("damping", {"value": -1.0, "unit": "s/m", "source": SRC}, "damping: must be >= 0"),
    ("stiffness", {"value": 1.0e5, "unit": "N/mm", "source": SRC}, "stiffness.unit"),
    ("friction", {"value": 0.2, "unit": "1", "source": SRC}, "friction_velocity: missing"),
    ("type", "box", "type: expected 'sphere'"),
    ("colour", "red", "unknown key 'colour'"),
    ("centre", {"value": [0.0, 0.0], "unit": "m", "source": SRC}, "centre.value: expected 1 or 3")])
def test_bad_contact_parameters_are_refused_naming_the_field(key: str, value: Any,
                                                             message: str) -> None:
    """Each malformed entry is refused with its dotted field name."""
    with pytest.raises(ConfigError, match=re.escape(message)):
        contact(**{key: value})
