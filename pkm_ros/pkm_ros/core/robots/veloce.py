"""VELOCE 4-DOF (3T-1R) parallel robot of seed 004 (Saied, Chemori, El Rafei, Francis, Pierrot):
four direct-drive rotary motors, rear arms, parallelogram forearms with ball joints and a
two-part traveling plate whose parts ride on one screw (seed 004 section 2.1).

The seed gives no geometry or masses; the values come from the Par4/VELOCE-class set proposed
in shared notes pkm-parameters.md section 5.3 ("light" set), every one stated in
``config/robots/veloce.yaml`` with its reason.

Geometry (z up, motor plane z = 0). Chain i (i = 1..4, azimuth a_i = 45, 135, 225, 315 deg):
    u_i = (cos a_i, sin a_i, 0) radial, w_i = e_z x u_i tangential (the motor axis)
    A_i = R_b u_i                                   motor axis point
    C_i = A_i + L (cos q_i u_i - sin q_i e_z)       elbow (q_i down from horizontal)
    B_i = p + r u_i + delta_i s(theta) e_z           plate attachment, p = (x, y, z)
    s(theta) = h0 + k theta,  k = lead / (2 pi)      separation of the plate parts
    |B_i - C_i| = l                                  parallelogram (centre line) closure
Chains 1, 3 (delta = 0) hold the lower part, chains 2, 4 (delta = 1) the upper one; the
relative z motion of the parts turns the screw, i.e. the tool, by theta (section 2.1).

Kinematics:
    IK (closed form per chain): E cos q + F sin q + G = 0 with (rho, tau, zeta) = B_i - A_i
        in (u_i, w_i, e_z), E = -2 L rho, F = 2 L zeta, G = rho^2 + tau^2 + zeta^2 + L^2 - l^2;
        q = atan2(F, E) + acos(-G / hypot(E, F))  (elbow-out branch)
    Equiprojectivity (eq 1): the ends of a rigid bar have equal velocity projections on it,
        s_i . B_i_dot = s_i . C_i_dot with s_i = B_i - C_i, so
        q_dot = J_m X_dot,  J_m = D^-1 A,  A_i = [s_i^T, delta_i k s_iz],  D_i = s_i . g_i,
        g_i = dC_i/dq_i = L (-sin q_i u_i - cos q_i e_z)
    Eq 2: q_ddot = J_m X_ddot + J_m_dot X_dot, with (J_m_dot X_dot)_i
        = (|s_i_dot|^2 - (s_i . h_i) q_i_dot^2) / D_i,  h_i = dg_i/dq_i  (from d2/dt2 |s_i|^2 = 0)
    FK: Newton on the closure equations |s_i|^2 - l^2 = 0, whose Jacobian is 2 A; to first
        order the step is X += J_m^-1 (q - IK(X)), i.e. Newton on the inverse Jacobian.

Paper model (eq 3-4), the seed's assumptions: half of each forearm's mass at the elbow, half
on the plate part it holds, forearm inertia neglected, no friction. Task-space plate dynamics
with X = (x, y, z, theta) [m, rad]:
    Mx = [[MTP I3, MUTP k e_z], [MUTP k e_z^T, Ms k^2]],  Gx = (0, 0, MTP g, MUTP k g)
    Gamma = Ia q_ddot - ma_ra g cos q + J_m^-T (Mx X_ddot + Gx) + Gamma_load
    Gamma_load = J_m^-T m_load (x_ddot, y_ddot, z_ddot + g, 0)   (payload on the tool, lower part)
    X_dot = J_m^-1 q_dot,  X_ddot = J_m^-1 (q_ddot - J_m_dot X_dot)
Joint-space form (eq 3): M = Ia I + J_m^-T Mx' J_m^-1 (Mx' = Mx with MTP + m_load),
    C = -J_m^-T Mx' J_m^-1 J_m_dot J_m^-1 (so M_dot - 2 C is skew), G = -ma_ra g cos q + J_m^-T Gx'.
Regressor (eq 4): Gamma = Y(q, q_dot, q_ddot) Phi, Phi = [MTP, MUTP, Ms, Ia, ma_ra, m_load].
The MTP and m_load columns of Y are identical (both are translating plate mass): only their
sum is identifiable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from pkm_ros.core.config import check_keys, physical, section
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.robots.veloce_chain import UPPER_CHAINS, build_pinocchio, chain_state

AZIMUTHS_RAD = np.deg2rad([45.0, 135.0, 225.0, 315.0])  # Par4 layout (notes section 5.3)
PARAMETER_NAMES = ("MTP", "MUTP", "Ms", "Ia", "ma_ra", "m_load")  # eq 4, seed 004 section 3.5


@dataclass(frozen=True)
class VeloceParameters:
    """Geometry, bodies, actuators and sensors of the robot (all SI)."""

    base_radius_m: float  # R_b: motor axis points from the centre [m]
    rear_arm_length_m: float  # L [m]
    forearm_length_m: float  # l: parallelogram length, ball centre to ball centre [m]
    plate_radius_m: float  # r: plate attachment points from the tool axis [m]
    plate_separation_m: float  # h0: upper-part height above the lower part at theta = 0 [m]
    separation_min_m: float  # screw stroke, lowest separation [m]
    separation_max_m: float  # screw stroke, highest separation [m]
    screw_lead_m: float  # axial travel per screw revolution [m/rev]
    q_min_rad: float  # actuator end stop [rad]
    q_max_rad: float  # actuator end stop [rad]
    home_z_m: float  # z of the home pose (FK start) [m]
    gravity_m_s2: float  # g along -z [m/s^2] (0 switches gravity off in model and plant)
    lower_plate_mass_kg: float  # lower part + tool + screw mass (rides with the lower part) [kg]
    upper_plate_mass_kg: float  # upper part with its nut [kg]
    forearm_mass_kg: float  # one parallelogram, both bars [kg]
    forearm_inertia_kg_m2: float  # one parallelogram about its centre, across the bars [kg*m^2]
    rear_arm_mass_kg: float  # [kg]
    rear_arm_com_m: float  # centre of mass from the motor axis [m]
    rear_arm_inertia_kg_m2: float  # rear arm about the motor axis [kg*m^2]
    rotor_inertia_kg_m2: float  # motor rotor + clamp hub about its axis [kg*m^2]
    screw_inertia_kg_m2: float  # screw + tool about the vertical axis [kg*m^2]

    @property
    def screw_k_m_rad(self) -> float:
        """k = lead / (2 pi): separation change per tool radian [m/rad]."""
        return self.screw_lead_m / (2.0 * math.pi)



@dataclass(frozen=True)
class Payload:
    """Mass carried by the tool (the plant's truth; the paper model's nominal m_load is 0)."""

    mass_kg: float = 0.0  # [kg]
    inertia_zz_kg_m2: float = 0.0  # about the tool axis [kg*m^2]


@dataclass(frozen=True)
class PaperParameters:
    """Phi of eq 4: the lumped parameters of the paper model.

    Attributes:
        MTP: Traveling plate mass incl. half of every forearm [kg].
        MUTP: Upper plate part incl. half of its two forearms [kg].
        Ms: MUTP plus the screw's equivalent mass I_screw / k^2 [kg].
        Ia: Arm inertia about the motor axis incl. rotor and half forearm at the elbow [kg*m^2].
        ma_ra: Arm first moment incl. half forearm at the elbow [kg*m].
        m_load: Payload mass [kg].
    """

    MTP: float
    MUTP: float
    Ms: float
    Ia: float
    ma_ra: float
    m_load: float = 0.0

    def vector(self) -> np.ndarray:
        """Phi = [MTP, MUTP, Ms, Ia, ma_ra, m_load]."""
        return np.array([self.MTP, self.MUTP, self.Ms, self.Ia, self.ma_ra, self.m_load])


def paper_parameters_from_bodies(p: VeloceParameters) -> PaperParameters:
    """Phi of the seed's split-mass model for the bodies ``p`` (payload not included)."""
    half = 0.5 * p.forearm_mass_kg
    k = p.screw_k_m_rad
    mutp = p.upper_plate_mass_kg + 2.0 * half
    return PaperParameters(
        MTP=p.lower_plate_mass_kg + p.upper_plate_mass_kg + 4.0 * half,
        MUTP=mutp,
        Ms=mutp + p.screw_inertia_kg_m2 / (k * k),
        Ia=p.rotor_inertia_kg_m2 + p.rear_arm_inertia_kg_m2 + half * p.rear_arm_length_m ** 2,
        ma_ra=p.rear_arm_mass_kg * p.rear_arm_com_m + half * p.rear_arm_length_m,
        m_load=0.0,
    )


# every key of the robot YAML's ``parameters`` (from_config reads each one)
PARAMETER_KEYS = ("base_radius", "rear_arm_length", "forearm_length", "plate_radius",
                  "plate_separation", "separation_min", "separation_max", "screw_lead", "q_min",
                  "q_max", "home_z", "gravity", "lower_plate_mass", "upper_plate_mass",
                  "forearm_mass", "forearm_inertia", "rear_arm_mass", "rear_arm_com",
                  "rear_arm_inertia", "rotor_inertia", "screw_inertia")
EXTRA_KEYS = ("payload",)  # top-level keys besides robots.ROBOT_KEYS


def from_config(data: dict[str, Any], where: str = "veloce") -> Veloce:
    """Build the robot from its YAML mapping (``config/robots/veloce.yaml``)."""
    p = section(data, "parameters", where)
    w = f"{where}.parameters"
    check_keys(p, PARAMETER_KEYS, w)
    params = VeloceParameters(
        base_radius_m=physical(p, "base_radius", "m", w, positive=True),
        rear_arm_length_m=physical(p, "rear_arm_length", "m", w, positive=True),
        forearm_length_m=physical(p, "forearm_length", "m", w, positive=True),
        plate_radius_m=physical(p, "plate_radius", "m", w, positive=True),
        plate_separation_m=physical(p, "plate_separation", "m", w, positive=True),
        separation_min_m=physical(p, "separation_min", "m", w, positive=True),
        separation_max_m=physical(p, "separation_max", "m", w, positive=True),
        screw_lead_m=physical(p, "screw_lead", "m", w, positive=True),
        q_min_rad=physical(p, "q_min", "rad", w),
        q_max_rad=physical(p, "q_max", "rad", w),
        home_z_m=physical(p, "home_z", "m", w),
        gravity_m_s2=physical(p, "gravity", "m/s^2", w),
        lower_plate_mass_kg=physical(p, "lower_plate_mass", "kg", w, positive=True),
        upper_plate_mass_kg=physical(p, "upper_plate_mass", "kg", w, positive=True),
        forearm_mass_kg=physical(p, "forearm_mass", "kg", w, positive=True),
        forearm_inertia_kg_m2=physical(p, "forearm_inertia", "kg*m^2", w, positive=True),
        rear_arm_mass_kg=physical(p, "rear_arm_mass", "kg", w, positive=True),
        rear_arm_com_m=physical(p, "rear_arm_com", "m", w, positive=True),
        rear_arm_inertia_kg_m2=physical(p, "rear_arm_inertia", "kg*m^2", w, positive=True),
        rotor_inertia_kg_m2=physical(p, "rotor_inertia", "kg*m^2", w, positive=True),
        screw_inertia_kg_m2=physical(p, "screw_inertia", "kg*m^2", w, positive=True),
    )
    validate_parameters(params, w)
    payload = payload_from_mapping(data.get("payload") or {}, f"{where}.payload")
    return Veloce(str(data.get("name", where)), params, payload, data.get("plant") or {})


def payload_from_mapping(data: dict[str, Any], where: str) -> Payload:
    """Payload from ``{mass, inertia_zz}`` physical entries (both optional, default 0)."""
    check_keys(data, ("mass", "inertia_zz"), where)
    mass = physical(data, "mass", "kg", where) if "mass" in data else 0.0
    inertia = physical(data, "inertia_zz", "kg*m^2", where) if "inertia_zz" in data else 0.0
    if mass < 0.0:
        raise ConfigError(f"{where}.mass: must be >= 0, got {mass:g}")
    if inertia < 0.0:
        raise ConfigError(f"{where}.inertia_zz: must be >= 0, got {inertia:g}")
    return Payload(mass, inertia)


def validate_parameters(p: VeloceParameters, where: str) -> None:
    """Raise ConfigError naming the field if the parameters cannot describe the robot."""
    if not p.q_min_rad < p.q_max_rad:
        raise ConfigError(f"{where}.q_min: must be below q_max "
                          f"({p.q_min_rad:g} >= {p.q_max_rad:g})")
    if not p.separation_min_m < p.plate_separation_m < p.separation_max_m:
        raise ConfigError(f"{where}.plate_separation: must lie inside "
                          f"(separation_min, separation_max)")
    if p.rear_arm_com_m > p.rear_arm_length_m:
        raise ConfigError(f"{where}.rear_arm_com: must not exceed rear_arm_length")
    if p.rear_arm_inertia_kg_m2 < p.rear_arm_mass_kg * p.rear_arm_com_m ** 2:
        raise ConfigError(f"{where}.rear_arm_inertia: below m r^2 about the motor axis")
    if p.forearm_length_m <= abs(p.base_radius_m - p.plate_radius_m):
        raise ConfigError(f"{where}.forearm_length: too short to reach the plate")
    if p.gravity_m_s2 < 0.0:
        raise ConfigError(f"{where}.gravity: must be >= 0 (it acts along -z)")


class Veloce(Robot):
    """Kinematics and the seed 004 paper model of VELOCE; builds the Pinocchio plant.

    The per-step paths (IK, joint reference, FK, model) are written as scalar arithmetic per
    chain: on 4-vectors it is several times cheaper than numpy calls. A = [s_i, delta_i k s_iz]
    is inverted in closed form from its structure (chains 1, 3 lower, 2, 4 upper): rows 1, 3
    and the combination s_4z row 2 - s_2z row 4 involve only the translation, a 3 x 3 system
    solved by cross products; theta follows from row 2.
    """

    task_names = ("x", "y", "z", "theta_z")
    command_kind = "effort"
    actuator_units = ("rad",) * 4
    command_units = ("N*m",) * 4
    parameter_names = PARAMETER_NAMES  # order of Phi (eq 4)

    def __init__(self, name: str, params: VeloceParameters, payload: Payload | None = None,
                 plant_section: dict[str, Any] | None = None) -> None:
        self.name = name
        self.params = params
        self.payload = payload or Payload()
        self.plant_section = plant_section or {}
        self.actuator_names = ("q1", "q2", "q3", "q4")
        self.actuator_lower = np.full(4, params.q_min_rad)
        self.actuator_upper = np.full(4, params.q_max_rad)
        self.paper_parameters = paper_parameters_from_bodies(params)
        self.home_pose = np.array([0.0, 0.0, params.home_z_m, 0.0])
        self.k = params.screw_k_m_rad  # [m/rad]
        self.g = params.gravity_m_s2  # [m/s^2]
        self.radial = np.stack([np.cos(AZIMUTHS_RAD), np.sin(AZIMUTHS_RAD), np.zeros(4)], axis=1)
        self.tangential = np.stack([-np.sin(AZIMUTHS_RAD), np.cos(AZIMUTHS_RAD), np.zeros(4)],
                                   axis=1)
        self.base_points = params.base_radius_m * self.radial  # A_i [m]
        self.plate_offsets = params.plate_radius_m * self.radial  # B_i - p at zero separation [m]
        self._L = params.rear_arm_length_m
        self._l2 = params.forearm_length_m ** 2
        self._h0 = params.plate_separation_m
        # per chain: u_x, u_y, w_x, w_y, A_x, A_y, (B - p)_x, (B - p)_y, delta
        self._chains = tuple(
            (float(u[0]), float(u[1]), float(w[0]), float(w[1]), float(a[0]), float(a[1]),
             float(o[0]), float(o[1]), float(up))
            for u, w, a, o, up in zip(self.radial, self.tangential, self.base_points,
                                      self.plate_offsets, UPPER_CHAINS))
        self._phi_nominal = self.paper_parameters.vector()

    # -- kinematics -------------------------------------------------------------------------
    def separation(self, theta: float) -> float:
        """s(theta) = h0 + k theta: height of the upper part above the lower one [m]."""
        return self._h0 + self.k * theta

    def ik(self, X: np.ndarray) -> np.ndarray:
        """Actuator angles [rad] for X = (x, y, z, theta_z) [m, rad], elbow-out branch.

        Raises:
            WorkspaceError: The pose is not finite, needs a separation outside the screw
                stroke, or is out of reach of a chain (the message names the pose).
        """
        return np.array(self._ik(*_pose(X)))

    def _ik(self, x: float, y: float, z: float, th: float) -> list[float]:
        p, L = self.params, self._L
        sep = self._h0 + self.k * th
        if not p.separation_min_m <= sep <= p.separation_max_m:
            raise WorkspaceError(
                f"pose {_fmt((x, y, z, th))} needs a plate separation of {sep:.6g} m, outside "
                f"the screw stroke [{p.separation_min_m:g}, {p.separation_max_m:g}] m")
        lengths = L * L - self._l2
        q = []
        for i, (ux, uy, wx, wy, ax, ay, ox, oy, up) in enumerate(self._chains):
            dx, dy, dz = x + ox - ax, y + oy - ay, z + up * sep
            rho, tau = dx * ux + dy * uy, dx * wx + dy * wy
            E, F = -2.0 * L * rho, 2.0 * L * dz
            c = -(rho * rho + tau * tau + dz * dz + lengths) / math.hypot(E, F)
            if not -1.0 < c < 1.0:
                raise WorkspaceError(f"pose {_fmt((x, y, z, th))} is out of reach of chain {i + 1}")
            qi = math.atan2(F, E) + math.acos(c)
            q.append(qi - 2.0 * math.pi if qi > math.pi else qi)
        return q

    def _geometry(self, x: float, y: float, z: float, th: float,
                  q: list[float]) -> list[tuple[float, ...]]:
        """Per chain: s = B - C, g = dC/dq, D = s . g, s . dg/dq, cos q."""
        L, sep = self._L, self._h0 + self.k * th
        out = []
        for (ux, uy, _, _, ax, ay, ox, oy, up), qi in zip(self._chains, q):
            cq, sq = math.cos(qi), math.sin(qi)
            sx = x + ox - ax - L * cq * ux
            sy = y + oy - ay - L * cq * uy
            sz = z + up * sep + L * sq
            gx, gy, gz = -L * sq * ux, -L * sq * uy, -L * cq
            d = sx * gx + sy * gy + sz * gz
            sh = L * (-cq * (sx * ux + sy * uy) + sq * sz)
            out.append((sx, sy, sz, gx, gy, gz, d, sh, cq))
        return out

    def _inverse_A(self, s: list[tuple[float, ...]], where: tuple[float, ...]
                   ) -> list[tuple[float, float, float, float]]:
        """Columns of A^-1 (A rows [s_i, delta_i k s_iz]) in closed form (see class doc)."""
        (a0, a1, a2), (b0, b1, b2), (c0, c1, c2), (e0, e1, e2) = (t[:3] for t in s)
        # rows n1 = s_1, n3 = s_3, n24 = s_4z s_2 - s_2z s_4 (chains 1..4 = indices 0..3)
        m0, m1, m2 = e2 * b0 - b2 * e0, e2 * b1 - b2 * e1, 0.0
        x3 = (c1 * m2 - c2 * m1, c2 * m0 - c0 * m2, c0 * m1 - c1 * m0)  # n3 x n24
        x1 = (m1 * a2 - m2 * a1, m2 * a0 - m0 * a2, m0 * a1 - m1 * a0)  # n24 x n1
        x2 = (a1 * c2 - a2 * c1, a2 * c0 - a0 * c2, a0 * c1 - a1 * c0)  # n1 x n3
        det = a0 * x3[0] + a1 * x3[1] + a2 * x3[2]
        k = self.k
        if abs(det) < 1e-12 or abs(b2) < 1e-9:
            raise WorkspaceError(f"pose {_fmt(where)} is at a parallel singularity")
        inv = 1.0 / det
        v1 = (x3[0] * inv, x3[1] * inv, x3[2] * inv)
        v3 = (x1[0] * inv, x1[1] * inv, x1[2] * inv)
        w = (x2[0] * inv, x2[1] * inv, x2[2] * inv)
        kb = 1.0 / (k * b2)
        s2v1 = b0 * v1[0] + b1 * v1[1] + b2 * v1[2]
        s2v3 = b0 * v3[0] + b1 * v3[1] + b2 * v3[2]
        s2w = b0 * w[0] + b1 * w[1] + b2 * w[2]
        return [(v1[0], v1[1], v1[2], -s2v1 * kb),
                (e2 * w[0], e2 * w[1], e2 * w[2], (1.0 - e2 * s2w) * kb),
                (v3[0], v3[1], v3[2], -s2v3 * kb),
                (-b2 * w[0], -b2 * w[1], -b2 * w[2], s2w / k)]

    def _task_columns(self, geo: list[tuple[float, ...]], where: tuple[float, ...]
                      ) -> list[tuple[float, float, float, float]]:
        """Columns T_j of J_m^-1 = A^-1 D: the plate velocity for a unit q_dot_j."""
        return [(c[0] * t[6], c[1] * t[6], c[2] * t[6], c[3] * t[6])
                for c, t in zip(self._inverse_A(geo, where), geo)]

    def fk(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Pose X for actuator angles q [rad]: Newton from ``guess`` (else the home pose).

        Raises:
            WorkspaceError: No assembly with the plate below the elbows and the separation
                inside the screw stroke converges near the guess or the home pose.
        """
        q_list = _floats(q)
        starts = [self.home_pose] if guess is None else [guess, self.home_pose]
        for start in starts:
            X = self._newton_fk(q_list, _floats(start))
            if X is not None:
                return np.array(X)
        raise WorkspaceError(f"actuators q = {_fmt(q_list)} rad give no assembly of the plate")

    def _newton_fk(self, q: list[float], X: list[float]) -> list[float] | None:
        """Newton on f_i = |B_i(X) - C_i(q)|^2 - l^2 = 0 (Jacobian 2 A); None if it fails."""
        L, l2, k, h0 = self._L, self._l2, self.k, self._h0
        # B_i - C_i = p + (ox - cx, oy - cy, -cz) + delta_i sep e_z: constant part per chain
        offsets = []
        for (ux, uy, _, _, ax, ay, ox, oy, up), qi in zip(self._chains, q):
            cq = L * math.cos(qi)
            offsets.append((ox - ax - cq * ux, oy - ay - cq * uy, L * math.sin(qi), up))
        x, y, z, th = X
        for _ in range(30):
            sep = h0 + k * th
            s = [(x + ox, y + oy, z + oz + up * sep) for ox, oy, oz, up in offsets]
            f0, f1, f2, f3 = (sx * sx + sy * sy + sz * sz - l2 for sx, sy, sz in s)
            if max(abs(f0), abs(f1), abs(f2), abs(f3)) < 1e-14:
                valid = (all(t[2] < 0.0 for t in s)
                         and self.params.separation_min_m <= sep <= self.params.separation_max_m)
                return [x, y, z, th] if valid else None
            try:
                c0, c1, c2, c3 = self._inverse_A(s, (x, y, z, th))
            except WorkspaceError:
                return None
            x -= 0.5 * (c0[0] * f0 + c1[0] * f1 + c2[0] * f2 + c3[0] * f3)
            y -= 0.5 * (c0[1] * f0 + c1[1] * f1 + c2[1] * f2 + c3[1] * f3)
            z -= 0.5 * (c0[2] * f0 + c1[2] * f1 + c2[2] * f2 + c3[2] * f3)
            th -= 0.5 * (c0[3] * f0 + c1[3] * f1 + c2[3] * f2 + c3[3] * f3)
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)
                    and math.isfinite(th)):
                return None
        return None

    def chain_vectors(self, X: np.ndarray, q: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """s_i = B_i - C_i, g_i = dC_i/dq_i (rows), D_i = s_i . g_i, A = [s_i, delta_i k s_iz]."""
        geo = np.array(self._geometry(*_pose(X), [float(v) for v in q]))
        A = np.column_stack([geo[:, :3], self.k * UPPER_CHAINS * geo[:, 2]])
        return geo[:, :3], geo[:, 3:6], geo[:, 6], A

    def inverse_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_m (eq 1) with q_dot = J_m X_dot, by equiprojectivity on every forearm: A / D."""
        _, _, d, A = self.chain_vectors(X, self.ik(X))
        return A / d[:, None]

    def inverse_jacobian_dot(self, X: np.ndarray, X_dot: np.ndarray) -> np.ndarray:
        """dJ_m/dt along X_dot (eq 2): d/dt (A_i / D_i) = A_dot_i / D_i - A_i D_dot_i / D_i^2."""
        pose, rate = _pose(X), [float(v) for v in X_dot]
        geo = self._geometry(*pose, self._ik(*pose))
        rows = []
        for t, (*_, up) in zip(geo, self._chains):
            sx, sy, sz, gx, gy, gz, d, sh, _ = t
            vz = rate[2] + up * self.k * rate[3]
            q_dot = (sx * rate[0] + sy * rate[1] + sz * vz) / d
            dx, dy, dz = rate[0] - gx * q_dot, rate[1] - gy * q_dot, vz - gz * q_dot
            d_dot = dx * gx + dy * gy + dz * gz + sh * q_dot
            r = d_dot / (d * d)
            rows.append((dx / d - sx * r, dy / d - sy * r, dz / d - sz * r,
                         up * self.k * (dz / d - sz * r)))
        return np.array(rows)

    def joint_reference(self, X: np.ndarray, X_dot: np.ndarray,
                        X_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q = IK(X), q_dot = J_m X_dot (eq 1), q_ddot = J_m X_ddot + J_m_dot X_dot (eq 2).

        Per chain (from d/dt and d2/dt2 of |s_i|^2 = l^2):
            q_dot_i = s_i . B_i_dot / D_i
            q_ddot_i = (s_i . B_i_ddot + |s_i_dot|^2 - (s_i . h_i) q_dot_i^2) / D_i
        """
        pose = _pose(X)
        q = self._ik(*pose)
        k = self.k
        vx, vy, vz0, vt = _floats(X_dot)
        ax, ay, az0, at = _floats(X_ddot)
        q_dot, q_ddot = [], []
        for t, (*_, up) in zip(self._geometry(*pose, q), self._chains):
            sx, sy, sz, gx, gy, gz, d, sh, _ = t
            vz, az = vz0 + up * k * vt, az0 + up * k * at
            qd = (sx * vx + sy * vy + sz * vz) / d
            dx, dy, dz = vx - gx * qd, vy - gy * qd, vz - gz * qd
            q_dot.append(qd)
            q_ddot.append((sx * ax + sy * ay + sz * az + dx * dx + dy * dy + dz * dz
                           - sh * qd * qd) / d)
        return np.array(q), np.array(q_dot), np.array(q_ddot)

    # -- the paper's dynamic model (eq 3-4) ---------------------------------------------------
    def _model_at(self, q: np.ndarray, guess: np.ndarray | None
                  ) -> tuple[list[tuple[float, ...]], list[tuple[float, ...]]]:
        """FK of q (from ``guess``), then the chain geometry and the columns of J_m^-1."""
        q_list = _floats(q)
        X = self._newton_fk(q_list, _floats(self.home_pose if guess is None else guess))
        if X is None:
            X = self.fk(q_list)  # retries from the home pose, else raises naming q
        pose = (float(X[0]), float(X[1]), float(X[2]), float(X[3]))
        geo = self._geometry(*pose, q_list)
        return geo, self._task_columns(geo, pose)

    def _velocity_terms(self, geo: list[tuple[float, ...]], T: list[tuple[float, ...]],
                        q_dot: list[float], q_dot_r: list[float]) -> list[float]:
        """b = J_m_dot(X, X_dot) J_m^-1 q_dot_r, X_dot = J_m^-1 q_dot, per chain:
        b_i = (s_i_dot . B_i_dot(X_dot_r) - q_dot_r,i D_i_dot) / D_i."""
        k = self.k
        X_dot = _combine(T, q_dot)
        X_dot_r = X_dot if q_dot_r is q_dot else _combine(T, q_dot_r)
        b = []
        for t, (*_, up), qd, qr in zip(geo, self._chains, q_dot, q_dot_r):
            gx, gy, gz, d, sh = t[3:8]
            dx = X_dot[0] - gx * qd
            dy = X_dot[1] - gy * qd
            dz = X_dot[2] + up * k * X_dot[3] - gz * qd
            d_dot = dx * gx + dy * gy + dz * gz + sh * qd
            vr = dx * X_dot_r[0] + dy * X_dot_r[1] + dz * (X_dot_r[2] + up * k * X_dot_r[3])
            b.append((vr - qr * d_dot) / d)
        return b

    def _plate_torque(self, T: list[tuple[float, ...]], geo: list[tuple[float, ...]],
                      phi: np.ndarray, a: list[float], q_ddot_r: list[float]) -> np.ndarray:
        """Ia q_ddot_r - ma_ra g cos q + J_m^-T (Mx a + Gx) for the task acceleration ``a``."""
        k, g = self.k, self.g
        m_t, m_u, m_s, i_a, m_r = (float(phi[0] + phi[5]), float(phi[1]), float(phi[2]),
                                   float(phi[3]), float(phi[4]))
        F = (m_t * a[0], m_t * a[1], m_t * (a[2] + g) + m_u * k * a[3],
             m_u * k * (a[2] + g) + m_s * k * k * a[3])
        return np.array([i_a * qr - m_r * g * t[8] + c[0] * F[0] + c[1] * F[1] + c[2] * F[2]
                         + c[3] * F[3] for c, t, qr in zip(T, geo, q_ddot_r)])

    def passivity_torque(self, q: np.ndarray, q_dot: np.ndarray, q_dot_r: np.ndarray,
                         q_ddot_r: np.ndarray, guess: np.ndarray | None = None,
                         phi: np.ndarray | None = None) -> np.ndarray:
        """M(q) q_ddot_r + C(q, q_dot) q_dot_r + G(q) + Gamma_load [N*m] (eq 3 terms; APD eq 9).

        Args:
            q, q_dot: Actual state [rad, rad/s] (the model's evaluation point).
            q_dot_r, q_ddot_r: Velocity and acceleration the terms multiply [rad/s, rad/s^2].
            guess: Start of the FK Newton (e.g. the reference pose); None: the home pose.
            phi: Paper parameters (eq 4); None: the nominal ones.
        """
        geo, T = self._model_at(q, guess)
        qd, qr, qa = _floats(q_dot), _floats(q_dot_r), _floats(q_ddot_r)
        b = self._velocity_terms(geo, T, qd, qr)
        a = _combine(T, [ai - bi for ai, bi in zip(qa, b)])
        return self._plate_torque(T, geo, self._phi(phi), a, qa)

    def inverse_dynamics(self, q: np.ndarray, q_dot: np.ndarray, q_ddot: np.ndarray,
                         guess: np.ndarray | None = None,
                         phi: np.ndarray | None = None) -> np.ndarray:
        """Gamma = M q_ddot + C q_dot + G + Gamma_load [N*m] (eq 3), nominal Phi by default."""
        return self.passivity_torque(q, q_dot, q_dot, q_ddot, guess, phi)

    def mass_matrix(self, q: np.ndarray, guess: np.ndarray | None = None,
                    phi: np.ndarray | None = None) -> np.ndarray:
        """M(q) [kg*m^2] of eq 3: Ia I + J_m^-T Mx J_m^-1."""
        _, T = self._model_at(q, guess)
        Mx, _ = self.task_mass_gravity(self._phi(phi))
        J_inv = np.array(T).T
        M = J_inv.T @ Mx @ J_inv
        M[np.diag_indices(4)] += self._phi(phi)[3]
        return M

    def coriolis_matrix(self, q: np.ndarray, q_dot: np.ndarray, guess: np.ndarray | None = None,
                        phi: np.ndarray | None = None) -> np.ndarray:
        """C(q, q_dot) [kg*m^2/s] of eq 3: -J_m^-T Mx J_m^-1 J_m_dot J_m^-1 (M_dot - 2C skew)."""
        geo, T = self._model_at(q, guess)
        qd = [float(v) for v in q_dot]
        Mx, _ = self.task_mass_gravity(self._phi(phi))
        J_inv = np.array(T).T
        columns = [self._velocity_terms(geo, T, qd, list(e)) for e in np.eye(4)]
        return -(J_inv.T @ Mx @ J_inv @ np.array(columns).T)

    def velocity_coupling(self, q: np.ndarray, q_dot: np.ndarray,
                          guess: np.ndarray | None = None,
                          phi: np.ndarray | None = None) -> np.ndarray:
        """C(q, q_dot) q_dot [N*m] of eq 3."""
        zero = np.zeros(4)
        return (self.passivity_torque(q, q_dot, q_dot, zero, guess, phi)
                - self.passivity_torque(q, zero, zero, zero, guess, phi))

    def gravity(self, q: np.ndarray, guess: np.ndarray | None = None,
                phi: np.ndarray | None = None) -> np.ndarray:
        """G(q) [N*m] of eq 3 (payload weight included when Phi has m_load)."""
        zero = np.zeros(4)
        return self.passivity_torque(q, zero, zero, zero, guess, phi)

    def task_mass_gravity(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mx [kg, kg*m, kg*m^2] and Gx [N, N*m] of the plate for Phi (payload in MTP)."""
        k, g = self.k, self.g
        m_t = phi[0] + phi[5]
        Mx = np.diag([m_t, m_t, m_t, phi[2] * k * k])
        Mx[2, 3] = Mx[3, 2] = phi[1] * k
        return Mx, np.array([0.0, 0.0, m_t * g, phi[1] * k * g])

    def regressor(self, q: np.ndarray, q_dot: np.ndarray, q_ddot: np.ndarray,
                  guess: np.ndarray | None = None) -> np.ndarray:
        """Y(q, q_dot, q_ddot) (4 x 6) of eq 4, columns ordered as PARAMETER_NAMES."""
        geo, T = self._model_at(q, guess)
        qd = [float(v) for v in q_dot]
        qa = [float(v) for v in q_ddot]
        b = self._velocity_terms(geo, T, qd, qd)
        a = _combine(T, [ai - bi for ai, bi in zip(qa, b)])
        out = np.empty((4, 6))
        out[:] = self._regressor_rows(T, geo, a, qa)
        return out

    def regressor_task(self, X: np.ndarray, X_ddot: np.ndarray, q: np.ndarray,
                       q_ddot: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Y from a consistent task reference (X, X_ddot) and joint reference (q, q_ddot).

        Equal to ``regressor(q, q_dot, q_ddot)`` when q = IK(X), q_dot = J_m X_dot and
        q_ddot = J_m X_ddot + J_m_dot X_dot, without the FK: what AFFPD (eq 10) evaluates on
        the desired trajectory.
        """
        pose = _pose(X)
        geo = self._geometry(*pose, _floats(q))
        rows = self._regressor_rows(self._task_columns(geo, pose), geo, _floats(X_ddot),
                                    _floats(q_ddot))
        out = np.empty((4, 6)) if out is None else out
        out[:] = rows
        return out

    def _regressor_rows(self, T: list[tuple[float, ...]], geo: list[tuple[float, ...]],
                        a: list[float], q_ddot: list[float]) -> list[tuple[float, ...]]:
        k, g = self.k, self.g
        az = a[2] + g
        rows = []
        for c, t, qa in zip(T, geo, q_ddot):
            translate = c[0] * a[0] + c[1] * a[1] + c[2] * az
            rows.append((translate, k * (c[2] * a[3] + c[3] * az), k * k * c[3] * a[3], qa,
                         -g * t[8], translate))
        return rows

    def _phi(self, phi: np.ndarray | None) -> np.ndarray:
        return self._phi_nominal if phi is None else np.asarray(phi, float)

    # -- plant ----------------------------------------------------------------------------------
    def mechanism(self) -> Mechanism:
        """The closed chain for the plant (with the robot's payload): the four arm joints
        driven, the ``tool`` frame on the lower plate part."""
        model, constraints, layout = build_pinocchio(self, self.payload)
        model.addFrame(pin.Frame("tool", layout.lower, pin.SE3.Identity(),
                                 pin.FrameType.OP_FRAME))
        lo, up = layout.lower_q, layout.upper_q
        lo_v, up_v = layout.lower_v, layout.upper_v
        h0, k = self.params.plate_separation_m, self.k

        def state_from_task(X: np.ndarray, X_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return chain_state(self, model, layout, X, X_dot)

        def task_from_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return (np.array([q[lo], q[lo + 1], q[lo + 2], (q[up] - h0) / k]),
                    np.array([v[lo_v], v[lo_v + 1], v[lo_v + 2], v[up_v] / k]))

        return Mechanism(
            model=model, constraints=constraints, actuator_names=self.actuator_names,
            actuated_joints=tuple(model.names[j] for j in layout.arms),
            actuator_units=self.actuator_units, actuator_ratio=np.ones(4), joint_home=np.zeros(4),
            joint_lower=self.actuator_lower.copy(), joint_upper=self.actuator_upper.copy(),
            task_names=self.task_names, state_from_task=state_from_task,
            task_from_state=task_from_state, check_pose=self.check_workspace)


def _pose(X: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, theta) as floats; WorkspaceError unless 4 finite values."""
    try:
        x, y, z, th = (float(v) for v in X)
    except (TypeError, ValueError):
        raise WorkspaceError(f"pose {X!r} is not 4 values (x, y, z, theta_z)") from None
    if not all(map(math.isfinite, (x, y, z, th))):
        raise WorkspaceError(f"pose {_fmt((x, y, z, th))} is not finite")
    return x, y, z, th


def _combine(T: list[tuple[float, ...]], weights: list[float]) -> list[float]:
    """sum_j T_j w_j: J_m^-1 applied to a joint vector (a task vector)."""
    (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = T
    w0, w1, w2, w3 = weights
    return [a0 * w0 + b0 * w1 + c0 * w2 + d0 * w3, a1 * w0 + b1 * w1 + c1 * w2 + d1 * w3,
            a2 * w0 + b2 * w1 + c2 * w2 + d2 * w3, a3 * w0 + b3 * w1 + c3 * w2 + d3 * w3]


def _floats(v: Any) -> list[float]:
    """A 1-D array or sequence as a list of Python floats."""
    return v.tolist() if isinstance(v, np.ndarray) else [float(x) for x in v]


def _fmt(v: Any) -> str:
    """[a, b, ...] with 6 significant digits (poses and angles in error messages)."""
    return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"
