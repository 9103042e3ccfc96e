"""ARROW redundant 5-DOF machining PKM of seed 002 (Saied, Chemori, Michelin, El Rafei,
Francis, Pierrot): a 3T-1R parallel module with six linear motors on three rails (two per
rail) and a turntable driven by two motors on one axis (seed 002 section 2.1).

Task coordinates X = (x, y, z, yaw, roll) [m, m, m, rad, rad]: the tool centre point P and the
platform rotation theta_z (``yaw``) about the vertical, both in the base frame, and the
turntable angle theta_x (``roll``) about its axis, the line through P0 = (0, y0, 0) parallel
to e_x. These are the machine coordinates the controllers, the G-code (X Y Z C A) and the
paper's criteria (eq 55-58) use. The tool's pose relative to the part follows from them as
T_part(theta_x)^-1 T_tool(x, y, z, theta_z), with T_part the rotation by theta_x about that
axis (`tool_in_part`).

The seed gives Table 1 (masses, lengths, inertias) but no joint coordinates; the geometry is the
self-consistent set proposed in shared notes pkm-parameters.md section 3.3, every value stated
in ``config/robots/arrow.yaml``:
    chain i = 1..6: slider on rail k = ceil(i/2) at A_i = (q_i, y_k, z_k), z = +Lz, 0, -Lz;
    D_i = P + Rz(theta_z) PD_i (eq 3), PD_1,2 = (0, 0, a), PD_3,4 = (0, -d, 0), PD_5,6 = (0, 0, -a);
    chains 1, 2, 5, 6: simple arms of length L_s; 3, 4: parallelograms of centre line L_p.

Inverse kinematics (eq 4-7): with h_i = z_i - z_di, w_i = y_i - y_di,
    |A_i^+ C_i| = sqrt(L_i^2 - h_i^2) + r_i                                   (5)
    |A_i^+ D_i|^2 = |A_i^+ C_i|^2 + r'_i^2                                     (4)
    q_i = x_di + (-1)^i sqrt(|A_i^+ D_i|^2 - w_i^2)                           (6, 7)
and for the turntable (eq 8) qT1 = theta_x, qT2 = -theta_x.

Inverse Jacobian J_m (q_dot = J_m X_dot, 8 x 5; eq 13 and 15): the module block is the exact
derivative of eq 7, row i = (1, g_y, g_z, -(R p)_y + g_y (R p)_x) with S_i the square root of
eq 7, g_y = (-1)^i w_i / S_i and g_z = (-1)^i |A^+C| h_i / (S_i sqrt(L_i^2 - h_i^2)) (the same
map as the seed's J_qPM^-1 J_XPM, without its intermediate angles); the turntable rows are
(0, 0, 0, 0, +-1). J_m_dot follows by differentiating these rows along X_dot. FK (which the
seed calls "difficult to establish if not impossible") is Gauss-Newton on eq 7,
X += J_m^+ (q - IK(X)), and theta_x = (qT1 - qT2) / 2.

Workspace (eq 25): |y - y0| <= 0.15 m, |z| <= 0.15 m, |theta_z|, |theta_x| <= 45 deg and every
slider within +-1.5 m; a pose outside is refused with the coordinate named.

Paper dynamic model (eq 16-24), the seed's assumptions (no friction; arm rotational inertia
neglected, half of each arm's mass on its slider, half at B_i on the platform; the B_i taken at
their home-pose positions, so M_P is constant in the platform frame):
    M_a q_ddot = Gamma - J_q^T f                                               (16)
    M_P X_ddot + Lambda_c X_dot = J_X^T f + m_P g                              (17)
    M_P = [[m, 0, 0, -m o_y], [0, m, 0, m o_x], [0, 0, m, 0], [-m o_y, m o_x, 0, I_pzz]]
    with o = Rz(theta_z) (b, b_y) the cluster's centre of mass from P; Lambda_c has only its
    4th column, (-m o_x theta_z_dot, -m o_y theta_z_dot, 0, 0). The seed prints it without the
    theta_z_dot factor, which would make Lambda_c X_dot a momentum, not a force; b_y = 0
    recovers its matrices; our geometry has (b, b_y) = (0.009, -0.051) m (mostly the
    parallelograms' half masses near D_3 = D_4), so b_y is kept.
    H = (M_P + J_m^T M_a J_m)^-1 J_m^T, Lambda = H M_a J_m_dot + (M_P + J_m^T M_a J_m)^-1 Lambda_c,
    A_G = (M_P + J_m^T M_a J_m)^-1 m_P g                                        (20, 21)
    Gamma_PM = H^+ (X_ddot + Lambda X_dot - A_G)                                (22)
The seed prints X_dot for X_ddot in the first term of eq 22 (a typo, corrected here). H^+ =
J_m (J_m^T J_m)^-1 (M_P + J_m^T M_a J_m), so eq 22 is the minimum-norm force vector with
J_m^T Gamma = w, the wrench of the motion, w = M X_ddot + (J_m^T M_a J_m_dot + Lambda_c) X_dot
- m_P g, which is how it is evaluated. Turntable (eq 23-24): I_T = 2 I_act + I_txx,
Gamma_T1 = I_T theta_x_ddot / 2, Gamma_T2 = -Gamma_T1 (springs cancel gravity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from pkm_ros.core.config import check_keys, physical, physical_per_joint, section
from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.robots.base import Robot

MODULE_NAMES = ("q1", "q2", "q3", "q4", "q5", "q6")
TURNTABLE_NAMES = ("qT1", "qT2")
ACTUATOR_NAMES = MODULE_NAMES + TURNTABLE_NAMES
TASK_NAMES = ("x", "y", "z", "yaw", "roll")  # yaw = theta_z, roll = theta_x (module doc)
PARALLELOGRAMS = (2, 3)  # chain indices (0-based) of the parallelogram arms III and IV
N_MODULE = 6
WORKSPACE_TOL = 1e-9  # [m or rad] slack on the eq 25 bounds (rounding of a pose on the border)


@dataclass(frozen=True)
class ChainGeometry:
    """One kinematic chain of the parallel module (all in the base frame, SI).

    Attributes:
        rail_y_m: y_i of the slider's spherical joint centre A_i [m].
        rail_z_m: z_i of A_i [m].
        arm_length_m: L_i, A_i to B_i [m].
        r_m: r_i = |B_i C_i| [m].
        r_prime_m: r'_i = |C_i D_i| [m].
        platform_point_m: PD_i^plat, D_i in the platform frame [m].
        sign: (-1)^i of eq 7 (slider on the -x or +x side of D_i).
    """

    rail_y_m: float
    rail_z_m: float
    arm_length_m: float
    r_m: float
    r_prime_m: float
    platform_point_m: tuple[float, float, float]
    sign: float


@dataclass(frozen=True)
class ArrowParameters:
    """Geometry, bodies and workspace of ARROW (SI); ``config/robots/arrow.yaml``."""

    rail_spacing_m: float  # Lz: z of rails 1 and 3 (+-Lz), rail 2 at 0 [m]
    rail_y_m: float  # y of the three rails [m]
    simple_point_m: float  # a: PD_1,2 = (0, 0, a), PD_5,6 = (0, 0, -a) [m]
    parallelogram_point_m: float  # d: PD_3,4 = (0, -d, 0) [m]
    r_m: float  # |B_i C_i| [m]
    r_prime_m: float  # |C_i D_i| [m]
    table_axis_y_m: float  # y0: turntable axis and workspace centre [m]
    simple_arm_length_m: float  # L_s [m]
    parallelogram_arm_length_m: float  # L_p [m]
    simple_cart_mass_kg: float  # [kg]
    parallelogram_cart_mass_kg: float  # [kg]
    simple_arm_linear_mass_kg_m: float  # [kg/m]
    parallelogram_arm_linear_mass_kg_m: float  # [kg/m]
    platform_mass_kg: float  # [kg]
    platform_inertia_kg_m2: float  # about the vertical through P [kg*m^2]
    platform_com_x_m: float  # b of the platform body alone (spindle offset) [m]
    yoke_mass_kg: float  # one B-C-D link (plant only; the paper model has none) [kg]
    turntable_actuator_inertia_kg_m2: float  # I_act [kg*m^2]
    turntable_total_inertia_kg_m2: float  # I_T [kg*m^2]
    gravity_m_s2: float  # along -z [m/s^2]
    slider_stroke_m: float  # |q_i| <= stroke (eq 25) [m]
    y_range_m: float  # |y - y0| <= range (eq 25) [m]
    z_range_m: float  # |z| <= range (eq 25) [m]
    theta_z_max_rad: float  # [rad]
    theta_x_max_rad: float  # [rad]

    def chains(self) -> tuple[ChainGeometry, ...]:
        """The six nominal chains (eq 3-7 layout of the module doc)."""
        lz, a, d = self.rail_spacing_m, self.simple_point_m, self.parallelogram_point_m
        rails = (lz, lz, 0.0, 0.0, -lz, -lz)
        points = ((0.0, 0.0, a), (0.0, 0.0, a), (0.0, -d, 0.0), (0.0, -d, 0.0),
                  (0.0, 0.0, -a), (0.0, 0.0, -a))
        return tuple(ChainGeometry(
            rail_y_m=self.rail_y_m, rail_z_m=z, arm_length_m=self.arm_length_m(i),
            r_m=self.r_m, r_prime_m=self.r_prime_m, platform_point_m=p,
            sign=-1.0 if i % 2 == 0 else 1.0) for i, (z, p) in enumerate(zip(rails, points)))

    def arm_length_m(self, i: int) -> float:
        """L_i of chain i (0-based) [m]."""
        return self.parallelogram_arm_length_m if i in PARALLELOGRAMS else self.simple_arm_length_m

    def arm_mass_kg(self, i: int) -> float:
        """Mass of arm i (0-based): linear mass times length (Table 1) [kg]."""
        linear = (self.parallelogram_arm_linear_mass_kg_m if i in PARALLELOGRAMS
                  else self.simple_arm_linear_mass_kg_m)
        return linear * self.arm_length_m(i)

    def cart_mass_kg(self, i: int) -> float:
        """Slider cart (with its motor's moving part) of chain i [kg]."""
        return self.parallelogram_cart_mass_kg if i in PARALLELOGRAMS else self.simple_cart_mass_kg

    @property
    def table_inertia_kg_m2(self) -> float:
        """I_txx = I_T - 2 I_act (eq 23) [kg*m^2]."""
        return self.turntable_total_inertia_kg_m2 - 2.0 * self.turntable_actuator_inertia_kg_m2


@dataclass(frozen=True)
class PlantOffsets:
    """The plant's assembly errors against the nominal geometry (the controllers never see
    them). Rails are per rail (1-3), arm lengths per chain, encoder zeros per actuator.

    Attributes:
        rail_y_m: Offset of y_k per rail [m], 3 values.
        rail_z_m: Offset of z_k per rail [m], 3 values.
        arm_length_m: Offset of L_i per chain [m], 6 values.
        slider_encoder_zero_m: Encoder reading minus true slider position [m], 6 values.
        turntable_encoder_zero_rad: Encoder reading minus true motor angle [rad], 2 values.
    """

    rail_y_m: tuple[float, ...] = (0.0,) * 3
    rail_z_m: tuple[float, ...] = (0.0,) * 3
    arm_length_m: tuple[float, ...] = (0.0,) * 6
    slider_encoder_zero_m: tuple[float, ...] = (0.0,) * 6
    turntable_encoder_zero_rad: tuple[float, ...] = (0.0,) * 2

    def apply(self, chains: tuple[ChainGeometry, ...]) -> tuple[ChainGeometry, ...]:
        """The chains as assembled: rail and arm-length offsets added."""
        return tuple(replace(c, rail_y_m=c.rail_y_m + self.rail_y_m[i // 2],
                             rail_z_m=c.rail_z_m + self.rail_z_m[i // 2],
                             arm_length_m=c.arm_length_m + self.arm_length_m[i])
                     for i, c in enumerate(chains))

    def encoder_zero(self) -> np.ndarray:
        """Per actuator, reading minus truth [m or rad] (8 values)."""
        return np.array(self.slider_encoder_zero_m + self.turntable_encoder_zero_rad)


# every key of the robot YAML's ``parameters`` (from_config reads each one)
PARAMETER_KEYS = ("rail_spacing", "rail_y", "simple_point", "parallelogram_point", "r", "r_prime",
                  "table_axis_y", "simple_arm_length", "parallelogram_arm_length",
                  "simple_cart_mass", "parallelogram_cart_mass", "simple_arm_linear_mass",
                  "parallelogram_arm_linear_mass", "platform_mass", "platform_inertia",
                  "platform_com_x", "yoke_mass", "turntable_actuator_inertia",
                  "turntable_total_inertia", "gravity", "slider_stroke", "y_range", "z_range",
                  "theta_z_max", "theta_x_max")
EXTRA_KEYS = ("plant_geometry_offsets",)  # top-level keys besides robots.ROBOT_KEYS


def from_config(data: dict[str, Any], where: str = "arrow") -> Arrow:
    """Build the robot from its YAML mapping (``config/robots/arrow.yaml``)."""
    p = section(data, "parameters", where)
    w = f"{where}.parameters"
    check_keys(p, PARAMETER_KEYS, w)

    def length(key: str, positive: bool = True) -> float:
        return physical(p, key, "m", w, positive=positive)

    params = ArrowParameters(
        rail_spacing_m=length("rail_spacing"),
        rail_y_m=length("rail_y", positive=False),
        simple_point_m=length("simple_point"),
        parallelogram_point_m=length("parallelogram_point"),
        r_m=length("r", positive=False),
        r_prime_m=length("r_prime", positive=False),
        table_axis_y_m=length("table_axis_y"),
        simple_arm_length_m=length("simple_arm_length"),
        parallelogram_arm_length_m=length("parallelogram_arm_length"),
        simple_cart_mass_kg=physical(p, "simple_cart_mass", "kg", w, positive=True),
        parallelogram_cart_mass_kg=physical(p, "parallelogram_cart_mass", "kg", w, positive=True),
        simple_arm_linear_mass_kg_m=physical(p, "simple_arm_linear_mass", "kg/m", w,
                                             positive=True),
        parallelogram_arm_linear_mass_kg_m=physical(p, "parallelogram_arm_linear_mass", "kg/m",
                                                    w, positive=True),
        platform_mass_kg=physical(p, "platform_mass", "kg", w, positive=True),
        platform_inertia_kg_m2=physical(p, "platform_inertia", "kg*m^2", w, positive=True),
        platform_com_x_m=length("platform_com_x", positive=False),
        yoke_mass_kg=physical(p, "yoke_mass", "kg", w, positive=True),
        turntable_actuator_inertia_kg_m2=physical(p, "turntable_actuator_inertia", "kg*m^2", w,
                                                  positive=True),
        turntable_total_inertia_kg_m2=physical(p, "turntable_total_inertia", "kg*m^2", w,
                                               positive=True),
        gravity_m_s2=physical(p, "gravity", "m/s^2", w),
        slider_stroke_m=length("slider_stroke"),
        y_range_m=length("y_range"),
        z_range_m=length("z_range"),
        theta_z_max_rad=physical(p, "theta_z_max", "rad", w, positive=True),
        theta_x_max_rad=physical(p, "theta_x_max", "rad", w, positive=True),
    )
    validate_parameters(params, w)
    offsets = offsets_from_mapping(data.get("plant_geometry_offsets") or {},
                                   f"{where}.plant_geometry_offsets")
    return Arrow(str(data.get("name", where)), params, offsets, data.get("plant") or {})


def offsets_from_mapping(data: dict[str, Any], where: str) -> PlantOffsets:
    """PlantOffsets from ``{rail_y, rail_z, arm_length, slider_encoder_zero,
    turntable_encoder_zero}`` physical entries (each optional, default 0)."""
    check_keys(data, ("rail_y", "rail_z", "arm_length", "slider_encoder_zero",
                      "turntable_encoder_zero"), where)

    def values(key: str, unit: str, n: int) -> tuple[float, ...]:
        return tuple(physical_per_joint(data, key, unit, where, n, minimum=None,
                                        default=0.0).tolist())

    return PlantOffsets(rail_y_m=values("rail_y", "m", 3), rail_z_m=values("rail_z", "m", 3),
                        arm_length_m=values("arm_length", "m", 6),
                        slider_encoder_zero_m=values("slider_encoder_zero", "m", 6),
                        turntable_encoder_zero_rad=values("turntable_encoder_zero", "rad", 2))


def validate_parameters(p: ArrowParameters, where: str) -> None:
    """Raise ConfigError naming the field if the parameters cannot describe the robot."""
    if not p.rail_spacing_m > p.simple_point_m:
        raise ConfigError(f"{where}.rail_spacing: must exceed simple_point (eq 1: Lz > a)")
    if p.rail_spacing_m - p.simple_point_m <= p.z_range_m:
        raise ConfigError(f"{where}.z_range: the simple arms would pass the horizontal "
                          f"(z = Lz - a = {p.rail_spacing_m - p.simple_point_m:g} m) inside it")
    if p.table_inertia_kg_m2 <= 0.0:
        raise ConfigError(f"{where}.turntable_total_inertia: must exceed twice "
                          "turntable_actuator_inertia (eq 23)")
    if p.gravity_m_s2 < 0.0:
        raise ConfigError(f"{where}.gravity: must be >= 0 (it acts along -z)")
    for key, value in (("theta_z_max", p.theta_z_max_rad), ("theta_x_max", p.theta_x_max_rad)):
        if value >= 0.5 * math.pi:
            raise ConfigError(f"{where}.{key}: must be below pi/2, got {value:g} rad")


def chain_row(c: ChainGeometry, x: float, y: float, z: float, cos_t: float, sin_t: float
              ) -> tuple[float, ...]:
    """Eq 3-7 for one chain: (q, J row (4), D_x, D_y, w, h, sqrt(L^2 - h^2), |A^+C|, S).

    Raises:
        ValueError: The arm cannot reach (L^2 <= h^2) or eq 7's radicand is <= 0.
    """
    px, py, pz = c.platform_point_m
    rpx, rpy = cos_t * px - sin_t * py, sin_t * px + cos_t * py
    dx, dy = x + rpx, y + rpy
    w, h = c.rail_y_m - dy, c.rail_z_m - (z + pz)
    radicand = c.arm_length_m * c.arm_length_m - h * h
    if radicand <= 0.0:
        raise ValueError("arm too short for the height")
    cl = math.sqrt(radicand)
    ell = cl + c.r_m
    s2 = ell * ell + c.r_prime_m * c.r_prime_m - w * w
    if s2 <= 0.0:
        raise ValueError("eq 7 has no real solution")
    s = math.sqrt(s2)
    gy = c.sign * w / s
    gz = c.sign * ell * h / (cl * s)
    return (dx + c.sign * s, 1.0, gy, gz, gy * rpx - rpy, dx, dy, w, h, cl, ell, s)


def chain_row_dot(c: ChainGeometry, t: tuple[float, ...], cos_t: float, sin_t: float,
                  v: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """d/dt of (g_y, g_z, J_i4) of a chain along the module rates v = (x, y, z, theta_z)_dot
    (the first entry of the row, 1, is constant), from `chain_row`'s terms ``t``."""
    px, py, _ = c.platform_point_m
    rpx, rpy = cos_t * px - sin_t * py, sin_t * px + cos_t * py
    _, _, gy, gz, _, _, _, w, h, cl, ell, s = t
    th_dot = v[3]
    w_dot = -(v[1] + th_dot * rpx)
    h_dot = -v[2]
    cl_dot = -h * h_dot / cl
    s_dot = (ell * cl_dot - w * w_dot) / s
    gy_dot = c.sign * (w_dot * s - w * s_dot) / (s * s)
    gz_dot = (c.sign * (cl_dot * h + ell * h_dot) - gz * (cl_dot * s + cl * s_dot)) / (cl * s)
    # J_i4 = g_y (R p)_x - (R p)_y,  d(R p)/dt = theta_dot (-(R p)_y, (R p)_x)
    return gy_dot, gz_dot, gy_dot * rpx - gy * th_dot * rpy - th_dot * rpx


class ArrowKinematics:
    """Eq 3-15 for one set of chains (nominal for the controllers, assembled for the plant).

    Per-step paths are scalar arithmetic per chain (see `chain_row`), as on VELOCE.
    """

    def __init__(self, chains: tuple[ChainGeometry, ...], params: ArrowParameters) -> None:
        self.chains = chains
        self.params = params
        self.home_pose = np.array([0.0, params.table_axis_y_m, 0.0, 0.0, 0.0])

    def check_pose(self, X: Any) -> tuple[float, float, float, float, float]:
        """The pose as 5 floats; WorkspaceError naming the coordinate outside eq 25."""
        pose = _pose(X)
        p = self.params
        bounds = ((1, "y - y0", pose[1] - p.table_axis_y_m, p.y_range_m, "m"),
                  (2, "z", pose[2], p.z_range_m, "m"),
                  (3, "yaw (theta_z)", pose[3], p.theta_z_max_rad, "rad"),
                  (4, "roll (theta_x)", pose[4], p.theta_x_max_rad, "rad"))
        for _, name, value, limit, unit in bounds:
            if abs(value) > limit + WORKSPACE_TOL:
                raise WorkspaceError(f"pose {_fmt(pose)}: {name} = {value:.6g} {unit} is "
                                     f"outside the workspace +-{limit:g} {unit} (seed 002 eq 25)")
        return pose

    def rows(self, pose: tuple[float, ...]) -> list[tuple[float, ...]]:
        """`chain_row` of every chain at ``pose``; WorkspaceError naming the chain."""
        x, y, z, th = pose[0], pose[1], pose[2], pose[3]
        cos_t, sin_t = math.cos(th), math.sin(th)
        out = []
        for i, c in enumerate(self.chains):
            try:
                out.append(chain_row(c, x, y, z, cos_t, sin_t))
            except ValueError as error:
                raise WorkspaceError(f"pose {_fmt(pose)} is out of reach of chain {i + 1}: "
                                     f"{error}") from None
        return out

    def ik(self, X: Any) -> np.ndarray:
        """Actuator positions (q1..q6 [m], qT1, qT2 [rad]) for X (eq 7, 8)."""
        pose = self.check_pose(X)
        q = [t[0] for t in self.rows(pose)]
        return np.array([*q, pose[4], -pose[4]])

    def module_jacobian(self, pose: tuple[float, ...]) -> np.ndarray:
        """The 6 x 4 module block of J_m at a checked pose."""
        return np.array([t[1:5] for t in self.rows(pose)])

    def inverse_jacobian(self, X: Any) -> np.ndarray:
        """J_m (8 x 5) with q_dot = J_m X_dot (eq 13, 15)."""
        out = np.zeros((8, 5))
        out[:N_MODULE, :4] = self.module_jacobian(self.check_pose(X))
        out[6, 4], out[7, 4] = 1.0, -1.0
        return out

    def inverse_jacobian_dot(self, X: Any, X_dot: Any) -> np.ndarray:
        """dJ_m/dt along X_dot (8 x 5; the turntable rows are constant)."""
        pose = self.check_pose(X)
        v = _floats(X_dot)
        cos_t, sin_t = math.cos(pose[3]), math.sin(pose[3])
        out = np.zeros((8, 5))
        for i, (c, t) in enumerate(zip(self.chains, self.rows(pose))):
            out[i, 1:4] = chain_row_dot(c, t, cos_t, sin_t, (v[0], v[1], v[2], v[3]))
        return out

    def joint_reference(self, X: Any, X_dot: Any, X_ddot: Any
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q = IK(X), q_dot = J_m X_dot, q_ddot = J_m X_ddot + J_m_dot X_dot in one pass."""
        pose = self.check_pose(X)
        v, a = _floats(X_dot), _floats(X_ddot)
        cos_t, sin_t = math.cos(pose[3]), math.sin(pose[3])
        vm = (v[0], v[1], v[2], v[3])
        q, q_dot, q_ddot = [], [], []
        for c, t in zip(self.chains, self.rows(pose)):
            gy_dot, gz_dot, g4_dot = chain_row_dot(c, t, cos_t, sin_t, vm)
            q.append(t[0])
            q_dot.append(v[0] + t[2] * v[1] + t[3] * v[2] + t[4] * v[3])
            q_ddot.append(a[0] + t[2] * a[1] + t[3] * a[2] + t[4] * a[3]
                          + gy_dot * v[1] + gz_dot * v[2] + g4_dot * v[3])
        return (np.array([*q, pose[4], -pose[4]]), np.array([*q_dot, v[4], -v[4]]),
                np.array([*q_ddot, a[4], -a[4]]))

    def fk(self, q: Any, guess: Any | None = None) -> np.ndarray:
        """Pose for actuator positions q: Gauss-Newton on eq 7 from ``guess`` (else home),
        theta_x = (qT1 - qT2) / 2 (least squares of eq 8).

        Raises:
            WorkspaceError: q is not 8 finite values, or no pose near the start reproduces
                the six sliders to 1e-12 m in the least-squares sense.
        """
        values = _floats(q)
        if len(values) != 8 or not all(map(math.isfinite, values)):
            raise WorkspaceError(f"actuators q = {q!r} are not 8 finite values")
        target = np.array(values[:N_MODULE])
        X = np.array(_floats(self.home_pose if guess is None else guess), dtype=float)
        X[4] = 0.5 * (values[6] - values[7])
        for _ in range(30):
            try:
                rows = self.rows(_pose(X))
            except WorkspaceError:
                break
            residual = target - np.array([t[0] for t in rows])
            J = np.array([t[1:5] for t in rows])
            step = np.linalg.lstsq(J, residual, rcond=None)[0]
            X[:4] += step
            if float(np.max(np.abs(step))) < 1e-13:
                return X
        raise WorkspaceError(f"actuators q = {_fmt(values)} give no assembly of the platform "
                             "near the start pose")


class Arrow(Robot):
    """Kinematics and the seed 002 paper model of ARROW; builds the Pinocchio plant.

    Attributes:
        nominal: Kinematics of the nominal geometry (controllers, trajectory, metrics).
        assembled: Kinematics of the plant's geometry (nominal + `PlantOffsets`).
        redundancy_groups: Actuators regularised together (eq 46: module and turntable).
    """

    task_names = TASK_NAMES
    command_kind = "effort"  # six forces [N] and two torques [N*m]
    actuator_units = ("m",) * 6 + ("rad",) * 2
    command_units = ("N",) * 6 + ("N*m",) * 2
    redundancy_groups: ClassVar[dict[str, tuple[str, ...]]] = {  # regularised apart (eq 46)
        "module": MODULE_NAMES, "turntable": TURNTABLE_NAMES}

    def __init__(self, name: str, params: ArrowParameters, offsets: PlantOffsets | None = None,
                 plant_section: dict[str, Any] | None = None) -> None:
        self.name = name
        self.params = params
        self.offsets = offsets or PlantOffsets()
        self.plant_section = plant_section or {}
        self.actuator_names = ACTUATOR_NAMES
        stroke, tilt = params.slider_stroke_m, params.theta_x_max_rad
        self.actuator_lower = np.array([-stroke] * N_MODULE + [-tilt, -tilt])
        self.actuator_upper = np.array([stroke] * N_MODULE + [tilt, tilt])
        self.nominal = ArrowKinematics(params.chains(), params)
        self.assembled = ArrowKinematics(self.offsets.apply(params.chains()), params)
        self.home_pose = self.nominal.home_pose
        self.g = params.gravity_m_s2
        self._lump_masses()

    def _lump_masses(self) -> None:
        """m_as, m_ap (eq 16), m_P (eq 18), I_pzz (eq 19) and the cluster's centre of mass
        (b, b_y) from the arms' half masses at B_i at the home pose."""
        p = self.params
        half = [0.5 * p.arm_mass_kg(i) for i in range(N_MODULE)]
        self.actuator_masses = np.array([p.cart_mass_kg(i) + half[i] for i in range(N_MODULE)])
        points = home_b_points(self.nominal)
        m = p.platform_mass_kg + sum(half)
        first = np.array([p.platform_mass_kg * p.platform_com_x_m, 0.0])
        inertia = p.platform_inertia_kg_m2
        for mi, b in zip(half, points):
            first += mi * b[:2]
            inertia += mi * float(b[0] ** 2 + b[1] ** 2)
        self.platform_mass = m  # m_P [kg]
        self.platform_com = first / m  # (b, b_y) in the platform frame [m]
        self.platform_inertia = inertia  # I_pzz about the vertical through P [kg*m^2]
        self.turntable_inertia = p.turntable_total_inertia_kg_m2  # I_T (eq 23) [kg*m^2]

    # -- kinematics (nominal geometry) ------------------------------------------------------
    def ik(self, X: np.ndarray) -> np.ndarray:
        """Actuator positions for X (eq 7-8); WorkspaceError outside eq 25."""
        return self.nominal.ik(X)

    def fk(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """Pose for actuator positions (Gauss-Newton on eq 7)."""
        return self.nominal.fk(q, guess)

    def inverse_jacobian(self, X: np.ndarray) -> np.ndarray:
        """J_m (8 x 5), q_dot = J_m X_dot."""
        return self.nominal.inverse_jacobian(X)

    def inverse_jacobian_dot(self, X: np.ndarray, X_dot: np.ndarray) -> np.ndarray:
        """dJ_m/dt along X_dot."""
        return self.nominal.inverse_jacobian_dot(X, X_dot)

    def joint_reference(self, X: np.ndarray, X_dot: np.ndarray,
                        X_ddot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q_dot, q_ddot) of a task reference, in one pass."""
        return self.nominal.joint_reference(X, X_dot, X_ddot)

    def tool_in_part(self, X: np.ndarray) -> np.ndarray:
        """The tool's pose relative to the part: 4 x 4 T_part(theta_x)^-1 T_tool (module doc),
        the part frame on the turntable axis at (0, y0, 0) [m]."""
        x, y, z, th, tx = self.nominal.check_pose(X)
        tool = np.eye(4)
        tool[:3, :3] = _rz(th)
        tool[:3, 3] = (x, y, z)
        part = np.eye(4)
        part[:3, :3] = _rx(tx)
        part[1, 3] = self.params.table_axis_y_m
        return np.linalg.solve(part, tool)

    # -- the paper's dynamic model (eq 16-24) -------------------------------------------------
    def platform_mass_matrix(self, theta_z: float) -> np.ndarray:
        """M_P of eq 17 (4 x 4) [kg, kg*m, kg*m^2]."""
        m, (ox, oy) = self.platform_mass, _rotate2(self.platform_com, theta_z)
        return np.array([[m, 0.0, 0.0, -m * oy], [0.0, m, 0.0, m * ox], [0.0, 0.0, m, 0.0],
                         [-m * oy, m * ox, 0.0, self.platform_inertia]])

    def platform_coriolis(self, theta_z: float, theta_z_dot: float) -> np.ndarray:
        """Lambda_c of eq 17 (4 x 4), with the theta_z_dot factor the seed omits [kg/s*m]."""
        m, (ox, oy) = self.platform_mass, _rotate2(self.platform_com, theta_z)
        out = np.zeros((4, 4))
        out[0, 3], out[1, 3] = -m * ox * theta_z_dot, -m * oy * theta_z_dot
        return out

    def module_wrench(self, X: np.ndarray, X_dot: np.ndarray, X_ddot: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """(w, J_m) of the parallel module: the task wrench the sliders must produce,
        w = (M_P + J^T M_a J) X_ddot + (J^T M_a J_dot + Lambda_c) X_dot - m_P g [N, N*m],
        and the 6 x 4 J_m at X (nominal geometry)."""
        pose = self.nominal.check_pose(X)
        v, a = _floats(X_dot), _floats(X_ddot)
        cos_t, sin_t = math.cos(pose[3]), math.sin(pose[3])
        rows = self.nominal.rows(pose)
        J = np.array([t[1:5] for t in rows])
        # M_a (J X_ddot + J_dot X_dot) = M_a q_ddot: the sliders' inertia forces
        force = np.empty(N_MODULE)
        vm = (v[0], v[1], v[2], v[3])
        for i, (c, t) in enumerate(zip(self.nominal.chains, rows)):
            gy_dot, gz_dot, g4_dot = chain_row_dot(c, t, cos_t, sin_t, vm)
            q_ddot = (a[0] + t[2] * a[1] + t[3] * a[2] + t[4] * a[3]
                      + gy_dot * v[1] + gz_dot * v[2] + g4_dot * v[3])
            force[i] = self.actuator_masses[i] * q_ddot
        w = J.T @ force + self.platform_mass_matrix(pose[3]) @ a[:4]
        w += self.platform_coriolis(pose[3], v[3]) @ v[:4]
        w[2] += self.platform_mass * self.g
        return w, J

    def inverse_dynamics_task(self, X: np.ndarray, X_dot: np.ndarray,
                              X_ddot: np.ndarray) -> np.ndarray:
        """Gamma (8) of eq 22 and 24 on a task motion [N x 6, N*m x 2]: the minimum-norm
        slider forces J_m (J_m^T J_m)^-1 w = H^+ (X_ddot + Lambda X_dot - A_G), and
        (I_T theta_x_ddot / 2, -I_T theta_x_ddot / 2)."""
        w, J = self.module_wrench(X, X_dot, X_ddot)
        out = np.empty(8)
        out[:N_MODULE] = J @ np.linalg.solve(J.T @ J, w)
        torque = 0.5 * self.turntable_inertia * float(X_ddot[4])
        out[6], out[7] = torque, -torque
        return out

    # -- plant ----------------------------------------------------------------------------------
    def mechanism(self) -> Mechanism:
        """The plant's closed chain with the assembly offsets (`arrow_chain.build_mechanism`)."""
        from pkm_ros.core.robots.arrow_chain import build_mechanism

        return build_mechanism(self)


def home_b_points(kinematics: ArrowKinematics) -> list[np.ndarray]:
    """B_i - P in the platform frame at the home pose (where eq 19 lumps the half arms) [m]."""
    from pkm_ros.core.robots.arrow_chain import chain_points

    X = kinematics.home_pose
    return [points["B"] - X[:3] for points in chain_points(kinematics, X)]


def _rotate2(v: np.ndarray, angle: float) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    return c * float(v[0]) - s * float(v[1]), s * float(v[0]) + c * float(v[1])


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _pose(X: Any) -> tuple[float, float, float, float, float]:
    """(x, y, z, theta_z, theta_x) as floats; WorkspaceError unless 5 finite values."""
    try:
        x, y, z, tz, tx = (float(v) for v in X)
    except (TypeError, ValueError):
        raise WorkspaceError(f"pose {X!r} is not 5 values (x, y, z, yaw, roll)") from None
    if not all(map(math.isfinite, (x, y, z, tz, tx))):
        raise WorkspaceError(f"pose {_fmt((x, y, z, tz, tx))} is not finite")
    return x, y, z, tz, tx


def _floats(v: Any) -> list[float]:
    """A 1-D array or sequence as a list of Python floats."""
    return v.tolist() if isinstance(v, np.ndarray) else [float(x) for x in v]


def _fmt(v: Any) -> str:
    """[a, b, ...] with 6 significant digits (poses in error messages)."""
    return "[" + ", ".join(f"{float(x):.6g}" for x in v) + "]"
