"""Pinocchio constraint dynamics of a closed kinematic chain, integrated at second order.

A parallel robot is a kinematic tree plus loop-closure constraints
(`pinocchio.RigidConstraintModel`). `ClosedChain.step` advances (q, v) over one substep h by
the explicit midpoint rule (RK2) on the constrained acceleration a(q, v, tau):

    a1 = a(q, v, tau(q, v))
    q_m = q (+) h/2 v,          v_m = v + h/2 a1
    a2 = a(q_m, v_m, tau(q_m, v_m))
    q' = q (+) h v_m,           v' = v + h a2

((+) is `pinocchio.integrate`, exact on the configuration manifold), so the error after a
fixed time falls as h^2. The Baumgarte corrector makes each loop-closure error e obey
e'' + Kd e' + Kp e = 0; its eigenvalues lambda = -Kd/2 +- sqrt(Kd^2/4 - Kp) must lie inside
the scheme's stability region |R(h lambda)| < 1, R(z) = 1 + z + z^2/2 (a convex region, so a
shorter substep stays stable). Semi-implicit Euler's gains (Kp = 1e8, Kd = 500) fail this at
h = 100 us (|R| = 1.09): with RK2 the corrector is best critically damped, Kp = w^2,
Kd = 2 w with w h <= 1 (|R| <= 0.5 at w h = 1).
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from pkm_ros.core.config import number
from pkm_ros.core.errors import ConfigError

GeneralizedForce = Callable[[float, np.ndarray, np.ndarray, np.ndarray], None]


def rk2_amplification(z: complex) -> float:
    """|R(z)| of the explicit midpoint rule for the test equation y' = lambda y, z = h lambda."""
    return abs(1.0 + z + 0.5 * z * z)


def corrector_eigenvalues(kp: float, kd: float) -> tuple[complex, complex]:
    """Roots of s^2 + Kd s + Kp: the loop-closure error modes [1/s]."""
    root = cmath.sqrt(0.25 * kd * kd - kp)
    return -0.5 * kd + root, -0.5 * kd - root


@dataclass(frozen=True)
class IntegratorConfig:
    """Integration settings of the closed chain.

    Attributes:
        max_substep_s: Longest internal step [s]; a control period is split into equal
            substeps no longer than this.
        baumgarte_kp: Position gain of the constraint corrector [1/s^2].
        baumgarte_kd: Velocity gain of the constraint corrector [1/s].
        proximal_mu: Proximal regularisation of the constraint solver [-]; > 0 is needed when
            a constraint has structurally zero rows (planar chains closed with 3D contacts).
        proximal_max_iter: Proximal iterations per solve [-].
    """

    max_substep_s: float = 1e-4
    baumgarte_kp: float = 2.5e7
    baumgarte_kd: float = 1e4
    proximal_mu: float = 1e-8
    proximal_max_iter: int = 10

    def __post_init__(self) -> None:
        if not self.max_substep_s > 0.0:
            raise ConfigError(f"plant.integrator.max_substep_s must be > 0, got "
                              f"{self.max_substep_s}")
        if self.baumgarte_kp < 0.0 or self.baumgarte_kd < 0.0:
            raise ConfigError("plant.integrator.baumgarte_kp and baumgarte_kd must be >= 0")
        for mode in corrector_eigenvalues(self.baumgarte_kp, self.baumgarte_kd):
            if mode != 0 and rk2_amplification(self.max_substep_s * mode) >= 1.0:
                raise ConfigError(
                    "plant.integrator: Baumgarte gains unstable for RK2 at max_substep_s = "
                    f"{self.max_substep_s:g} s: mode {mode:.4g} 1/s gives |R(h lambda)| = "
                    f"{rk2_amplification(self.max_substep_s * mode):.3f} >= 1 (choose "
                    "Kp = w^2, Kd = 2 w with w h <= 1)")

    @classmethod
    def from_mapping(cls, data: dict[str, Any], where: str) -> IntegratorConfig:
        """From a robot YAML's ``plant.integrator`` mapping (``max_substep_s``,
        ``baumgarte_kp``, ``baumgarte_kd``; each missing one keeps its default)."""
        unknown = sorted(set(data) - {"max_substep_s", "baumgarte_kp", "baumgarte_kd"})
        if unknown:
            raise ConfigError(f"{where}: unknown key '{unknown[0]}' (expected max_substep_s, "
                              "baumgarte_kp, baumgarte_kd)")
        return cls(
            max_substep_s=number(data, "max_substep_s", where, positive=True,
                                 default=cls.max_substep_s),
            baumgarte_kp=number(data, "baumgarte_kp", where, default=cls.baumgarte_kp),
            baumgarte_kd=number(data, "baumgarte_kd", where, default=cls.baumgarte_kd),
        )


class ClosedChain:
    """A Pinocchio tree with loop-closure constraints and its state (q, v).

    Attributes:
        q: Configuration (replaced by every step).
        v: Velocity (updated in place by every step).
        tau: Generalized force buffer of the stages [N or N*m per velocity coordinate].
        constraint_force: Stacked loop-closure forces of the last stage (the midpoint) [N],
            three per CONTACT_3D closure, in the closure's joint-1 frame.
        max_gap_m: Largest loop-closure gap seen at the start of a step that measured it [m]
            (read from the constraint data of the step's first stage, so it costs no
            kinematics pass of its own).
    """

    def __init__(self, model: pin.Model, constraints: Sequence[pin.RigidConstraintModel],
                 config: IntegratorConfig) -> None:
        """Args:
            model: Pinocchio model of the spanning tree.
            constraints: Loop closures (their Baumgarte gains are set here).
            config: Integration settings.
        """
        self.model = model
        self.data = model.createData()
        self.config = config
        for constraint in constraints:
            constraint.setBaumgarteCorrectorParameters(
                pin.BaumgarteCorrectorParameters(config.baumgarte_kp, config.baumgarte_kd))
        self.constraints = pin.StdVec_RigidConstraintModel(list(constraints))
        self.constraint_datas = pin.StdVec_RigidConstraintData(
            [c.createData() for c in self.constraints])
        pin.initConstraintDynamics(self.model, self.data, self.constraints, self.constraint_datas)
        self.settings = pin.ProximalSettings(1e-12, config.proximal_mu, config.proximal_max_iter)
        self.q = pin.neutral(model)
        self.v = np.zeros(model.nv)
        self.constraint_force = np.zeros(sum(c.residualSize() for c in self.constraints))
        self.tau = np.zeros(model.nv)
        self._v_mid = np.zeros(model.nv)
        self._dv = np.zeros(model.nv)
        self.max_gap_m = 0.0
        # c1Mc2 of each closure: the relative placement of its two frames, which every
        # constraint-dynamics call updates in place (held once: iterating the StdVec builds
        # a Python wrapper per element, 1 us each)
        self._closure_placements = [data.c1Mc2 for data in list(self.constraint_datas)]
        self._gap_data = model.createData()
        self._closures = [(c.joint1_id, c.joint1_placement.translation.copy(), c.joint2_id,
                           c.joint2_placement.translation.copy()) for c in self.constraints]

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Set the configuration and velocity (both copied)."""
        self.q = np.array(q, dtype=float)
        self.v = np.array(v, dtype=float)

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Constrained acceleration at (q, v) under the generalized force ``tau`` (a view of
        Pinocchio's data, overwritten by the next call)."""
        return pin.constraintDynamics(self.model, self.data, q, v, tau, self.constraints,
                                      self.constraint_datas, self.settings)

    def step(self, t_s: float, h: float, force: GeneralizedForce | None,
             measure_gap: bool = False) -> None:
        """One explicit-midpoint substep of length ``h`` [s] from time ``t_s``.

        Args:
            t_s: Time at the substep's start [s].
            h: Substep [s].
            force: ``force(t, q, v, tau)`` writes the generalized force at a stage into
                ``tau`` (actuators, friction, environment), called at t and t + h/2; None
                when it depends on neither time nor state: `tau` then holds it.
            measure_gap: Update ``max_gap_m`` with the gap of the state at the substep's
                start.
        """
        q, v, tau, dv = self.q, self.v, self.tau, self._dv
        if force is not None:
            force(t_s, q, v, tau)
        a1 = self.acceleration(q, v, tau)
        if measure_gap:
            worst = self.max_gap_m * self.max_gap_m
            for placement in self._closure_placements:
                d = placement.translation
                squared = float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
                if squared > worst:
                    worst = squared
            self.max_gap_m = math.sqrt(worst)
        v_mid = self._v_mid
        np.multiply(a1, 0.5 * h, out=v_mid)
        v_mid += v
        np.multiply(v, 0.5 * h, out=dv)
        q_mid = pin.integrate(self.model, q, dv)
        if force is not None:
            force(t_s + 0.5 * h, q_mid, v_mid, tau)
        a2 = self.acceleration(q_mid, v_mid, tau)
        np.copyto(self.constraint_force, self.data.lambda_c)
        np.multiply(v_mid, h, out=dv)
        self.q = pin.integrate(self.model, q, dv)
        np.multiply(a2, h, out=dv)
        v += dv

    def loop_closure_gap(self) -> float:
        """Largest distance between the two points of any loop closure [m]."""
        pin.forwardKinematics(self.model, self._gap_data, self.q)
        placements = self._gap_data.oMi
        worst = 0.0
        for joint1, point1, joint2, point2 in self._closures:
            d = placements[joint1].act(point1) - placements[joint2].act(point2)
            worst = max(worst, float(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
        return float(np.sqrt(worst))

    def substeps(self, dt_s: float) -> tuple[int, float]:
        """Number and length of the equal substeps that split ``dt_s``."""
        n = max(1, int(np.ceil(dt_s / self.config.max_substep_s - 1e-9)))
        return n, dt_s / n
