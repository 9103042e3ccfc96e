"""One plant for every robot: a `Mechanism` (Pinocchio closed chain) plus the parts its YAML
declares (actuators, friction, sensors, ratings, environment).

Each control period [t_k, t_k+1) holds the command (zero-order hold) and is split into equal
substeps h <= ``max_substep_s``. Each substep is a symmetric (Strang) split:
    1. parts with exact sub-models advance over h/2 with the joint velocity held
       (DC motor currents, friction bristles);
    2. the multibody state advances over h by the explicit midpoint rule
       (`ClosedChain.step`) with those parts' outputs held; the generalized force at each
       stage is the actuator effort + friction + J^T w of every environment wrench;
    3. the same parts advance over h/2 again with the new velocity.
A compliant transmission adds a motor side (qm, vm) per actuator: the actuator drives it,
J_m vm' = effort - F, and the joint receives the transmission effort F(qm - q, vm - v)
instead; (qm, vm) takes the same midpoint stages as (q, v).
The split and the midpoint rule are both second order, so the plant is. Ratings are checked
once per period, end stops after it.
"""

from __future__ import annotations

import cmath
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.mechanism import Mechanism
from pkm_ros.core.plant.actuators import ActuatorBank, ActuatorGroup
from pkm_ros.core.plant.base import Plant, check_end_stops
from pkm_ros.core.plant.closed_chain import ClosedChain, IntegratorConfig, rk2_amplification
from pkm_ros.core.plant.contact import SphereContact, SphereContactConfig
from pkm_ros.core.plant.force_sensor import WRENCH_AXES, JointWrenchSensors
from pkm_ros.core.plant.friction import LuGreFriction
from pkm_ros.core.plant.ratings import RatingsMonitor
from pkm_ros.core.plant.sensors import DriveSignal, Encoder
from pkm_ros.core.plant.transmission import CompliantTransmission
from pkm_ros.core.plant.view import MechanismView, MechanismViewer, SphereObstacle
from pkm_ros.core.plant.wrench_sensor import WrenchSensor, WrenchSensorConfig, subtree_mass_com
from pkm_ros.core.types import Measurement, Truth

JOINT_UNITS = {"prismatic": "m", "revolute": "rad"}


def _as_slice(indices: np.ndarray) -> slice | np.ndarray:
    """A slice for evenly spaced indices (reading it makes a view, not a gathered copy)."""
    steps = np.diff(indices)
    if indices.size > 1 and np.all(steps == steps[0]) and steps[0] > 0:
        return slice(int(indices[0]), int(indices[-1]) + 1, int(steps[0]))
    return indices


@dataclass
class PlantParts:
    """The parts a robot YAML's ``plant`` section declares, built.

    Attributes:
        actuators: Actuator groups covering every actuator once.
        encoder: Position sensor of the actuator coordinates.
        drive_velocity: The drives' velocity measurement, if they give one.
        drive_current: The drives' current measurement, if they give one.
        friction: Friction on the actuated joints, if modelled.
        transmission: Compliance (and backlash) between each motor and its joint, if
            modelled; the actuators then drive the motor sides.
        encoder_on_motor: With a transmission, the encoders read the motor sides (else the
            joints).
        ratings: Rating monitor, if the YAML rates the actuators.
        wrenches: External wrenches: (frame name, axes ``world``/``local``, source with
            ``wrench(t_s) -> (6,)``).
        contacts: Sphere contacts between a tool frame and a body frame.
        force_sensors: (sensor name, joint name) of each force/torque sensor.
        sensor_configs: Each sensor's measurement processing (tare, frame, noise), or None
            for the exact wrench in its joint frame.
    """

    actuators: list[ActuatorGroup]
    encoder: Encoder
    drive_velocity: DriveSignal | None = None
    drive_current: DriveSignal | None = None
    friction: LuGreFriction | None = None
    transmission: CompliantTransmission | None = None
    encoder_on_motor: bool = True
    ratings: RatingsMonitor | None = None
    wrenches: list[tuple[str, str, Any]] = field(default_factory=list)
    contacts: list[SphereContactConfig] = field(default_factory=list)
    force_sensors: list[tuple[str, str]] = field(default_factory=list)
    sensor_configs: list[WrenchSensorConfig | None] = field(default_factory=list)


class _AppliedWrench:
    """An external wrench on a frame, mapped to joint torques as J^T w."""

    def __init__(self, model: pin.Model, frame: str, axes: str, source: Any) -> None:
        if not model.existFrame(frame):
            known = ", ".join(f.name for f in model.frames[1:])
            raise ConfigError(f"plant.environment.wrenches: the model has no frame {frame!r} "
                              f"(frames: {known})")
        self.model = model
        self.data = model.createData()
        self.frame_id = model.getFrameId(frame)
        self.joint_id = model.frames[self.frame_id].parentJoint
        self.axes = axes
        self.reference = pin.LOCAL_WORLD_ALIGNED if axes == "world" else pin.LOCAL
        self.source = source
        self.wrench = np.zeros(6)

    def add_to(self, t_s: float, q: np.ndarray, tau: np.ndarray) -> None:
        """tau += J(q)^T w(t) with the frame Jacobian in the wrench's axes."""
        np.copyto(self.wrench, self.source.wrench(t_s))
        jacobian = pin.computeFrameJacobian(self.model, self.data, q, self.frame_id,
                                            self.reference)
        tau += jacobian.T @ self.wrench

    def joint_force(self, data: pin.Data) -> pin.Force:
        """The last wrench as a force on its parent joint, in that joint's frame (``data``
        holds the forward kinematics at the present configuration)."""
        frame = self.model.frames[self.frame_id]
        oMf = data.oMi[self.joint_id] * frame.placement
        at_origin = oMf if self.axes == "local" else pin.SE3(np.eye(3), oMf.translation)
        return (data.oMi[self.joint_id].inverse() * at_origin).act(pin.Force(self.wrench))


def _frame_id(model: pin.Model, frame: str, where: str) -> int:
    if not model.existFrame(frame):
        known = ", ".join(f.name for f in model.frames[1:])
        raise ConfigError(f"{where}: the model has no frame {frame!r} (frames: {known})")
    return model.getFrameId(frame)


class _AppliedContact:
    """A sphere on a body frame against a tool frame: f on the tool tip (J_tool^T f) and -f
    on the body at the contact point, at every stage."""

    def __init__(self, model: pin.Model, config: SphereContactConfig, where: str) -> None:
        self.model = model
        self.data = model.createData()
        self.law = SphereContact(config)
        self.config = config
        self.tool = _frame_id(model, config.tool, f"{where}.tool")
        self.body = _frame_id(model, config.body, f"{where}.body")
        self.tool_joint = model.frames[self.tool].parentJoint
        self.body_joint = model.frames[self.body].parentJoint
        self.centre = np.asarray(config.centre_m, dtype=float)
        self.wrench = np.zeros(6)  # on the tool tip, world axes [N, N*m]
        self._contact_point = np.zeros(3)

    def relative_state(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tip centre minus sphere centre, and tip velocity minus that of the body's point
        under the tip (world axes) at (q, v); leaves the kinematics in ``data``."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, v)
        tool = pin.updateFramePlacement(model, data, self.tool)
        body = pin.updateFramePlacement(model, data, self.body)
        centre = body.act(self.centre)
        r = tool.translation - centre
        v_tool = pin.getFrameVelocity(model, data, self.tool, pin.LOCAL_WORLD_ALIGNED).linear
        v_body = pin.getFrameVelocity(model, data, self.body, pin.LOCAL_WORLD_ALIGNED)
        v_point = v_body.linear + np.cross(v_body.angular, tool.translation - body.translation)
        return r, v_tool - v_point

    def add_to(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> None:
        """tau += J_tool^T f - J_body(point)^T f at (q, v)."""
        r, v_rel = self.relative_state(q, v)
        force = self.law.force(r, v_rel)
        self.wrench[:3] = force
        if not force.any():
            return
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        j_tool = pin.getFrameJacobian(model, data, self.tool, pin.LOCAL_WORLD_ALIGNED)
        tau += j_tool[:3].T @ force
        body = data.oMf[self.body]
        point = body.act(self.centre) + self.law.point
        j_body = pin.getFrameJacobian(model, data, self.body, pin.LOCAL_WORLD_ALIGNED)
        arm = point - body.translation  # v_point = v_o + w x arm = v_o - [arm]x w
        skew = np.array([[0.0, -arm[2], arm[1]], [arm[2], 0.0, -arm[0]],
                         [-arm[1], arm[0], 0.0]])
        tau -= (j_body[:3] - skew @ j_body[3:]).T @ force
        np.copyto(self._contact_point, point)

    def joint_forces(self, data: pin.Data) -> list[tuple[int, pin.Force]]:
        """The last contact force on the tool joint and its reaction on the body joint, each
        in its joint's frame (``data`` holds the kinematics of the present state)."""
        force = pin.Force(self.wrench[:3], np.zeros(3))
        tool = data.oMi[self.tool_joint]
        tip = self.model.frames[self.tool].placement
        on_tool = (tool.inverse() * pin.SE3(np.eye(3), (tool * tip).translation)).act(force)
        body = data.oMi[self.body_joint]
        on_body = (body.inverse() * pin.SE3(np.eye(3), self._contact_point)).act(-force)
        return [(self.tool_joint, on_tool), (self.body_joint, on_body)]


class ClosedChainPlant(Plant):
    """A robot's closed chain with its actuators, sensors, friction, ratings and environment.

    End stops: a joint leaving [joint_lower, joint_upper] raises EndStopError (the run stops
    with that event); under a ``stop`` ratings policy a rating exceeded raises RatingError.
    """

    def __init__(self, mechanism: Mechanism, parts: PlantParts,
                 integrator: IntegratorConfig) -> None:
        model = mechanism.model
        self.mechanism = mechanism
        self.parts = parts
        self.n_actuators = n = len(mechanism.actuator_names)
        self.chain = ClosedChain(model, mechanism.constraints, integrator)
        self._neutral_q = pin.neutral(model)
        self._viewer: MechanismViewer | None = None
        ids = mechanism.joint_ids()
        self._v_indices = np.array([model.joints[j].idx_v for j in ids])
        self._q_index = _as_slice(np.array([model.joints[j].idx_q for j in ids]))
        self._v_index = _as_slice(self._v_indices)
        self._joint_units = tuple(JOINT_UNITS[k] for k in mechanism.joint_kinds())
        self._joint_lower = tuple(float(x) for x in mechanism.joint_lower)
        self._joint_upper = tuple(float(x) for x in mechanism.joint_upper)
        self.actuators = ActuatorBank(parts.actuators, n)
        self.command_kind = self.actuators.command_kind
        self.motor_current_names = mechanism.actuator_names \
            if self.actuators.current is not None else ()
        self.internal_force_names = tuple(
            f"closure{i}_{axis}" for i, c in enumerate(self.chain.constraints)
            for axis in WRENCH_AXES[:c.residualSize()])
        self._wrenches = [_AppliedWrench(model, frame, axes, source)
                          for frame, axes, source in parts.wrenches]
        self._contacts = [_AppliedContact(model, config, f"plant.environment.contacts[{i}]")
                          for i, config in enumerate(parts.contacts)]
        self.environment_wrench_names = tuple(
            f"{frame}{i}_{axis}" for i, (frame, _, _) in enumerate(parts.wrenches)
            for axis in WRENCH_AXES) + tuple(
            f"contact{i}_{axis}" for i in range(len(parts.contacts)) for axis in WRENCH_AXES)
        self.sensors = JointWrenchSensors(model, parts.force_sensors, mechanism.constraints) \
            if parts.force_sensors else None
        self._wrench_sensors = self._processing(parts)
        self.sensor_wrench_names = tuple(
            f"{name}_{axis}" for name, _ in parts.force_sensors for axis in WRENCH_AXES)
        self._ratio = np.asarray(mechanism.actuator_ratio, dtype=float)
        self._home = np.asarray(mechanism.joint_home, dtype=float)
        self._joint_q = np.zeros(n)
        self._joint_v = np.zeros(n)
        self._stage_v = np.zeros(n)
        self._applied = np.zeros(n)
        self._actuator_q = np.zeros(n)
        self._actuator_v = np.zeros(n)
        self._sampled = False
        self._measurement = Measurement(
            position=np.zeros(n),
            velocity=np.zeros(n) if parts.drive_velocity else None,
            current=np.zeros(n) if parts.drive_current else None,
            wrench=np.zeros(6 * len(parts.force_sensors)) if parts.force_sensors else None)
        if parts.drive_current is not None and self.actuators.current is None:
            raise ConfigError("plant.sensors.drive_current: the actuators have no motor "
                              "current to measure (only dc_motor_ball_screw has electrics)")
        self._exact_parts = self.actuators.current is not None or parts.friction is not None
        self._stage_dependent = (parts.friction is not None or parts.transmission is not None
                                 or bool(self._wrenches) or bool(self._contacts))
        # motor side of a compliant transmission: state, midpoint state, accelerations
        self._motor_q, self._motor_v = np.zeros(n), np.zeros(n)
        self._motor_q_mid, self._motor_v_mid = np.zeros(n), np.zeros(n)
        self._motor_a = np.zeros(n)
        self._stage_q = np.zeros(n)
        self._first_stage = True
        self._h = 0.0
        self._time_s = 0.0
        self._events: list[str] = []

    # -- state ----------------------------------------------------------------------------------
    def reset(self, X0: np.ndarray) -> None:
        """Rest at task pose ``X0``; raises WorkspaceError if the robot cannot take it, and
        ConfigError if a part's stiff mode is unstable at the substep."""
        self.mechanism.check_pose(X0)
        self._sampled = False
        X0 = np.asarray(X0, dtype=float)
        q, v = self.mechanism.state_from_task(X0, np.zeros_like(X0))
        self.chain.set_state(q, v)
        self.actuators.reset()
        self.parts.encoder.reset()
        for part in (self.parts.friction, self.parts.ratings, self.parts.drive_velocity,
                     self.parts.drive_current):
            if part is not None:
                part.reset()
        self._applied[:] = 0.0
        self.chain.tau[:] = 0.0
        self.chain.max_gap_m = 0.0
        self._time_s = 0.0
        self._events.clear()
        self._sync()
        for i, contact in enumerate(self._contacts):
            contact.law.reset()
            r, _ = contact.relative_state(self.chain.q, self.chain.v)
            contact.law.check_start(r, f"plant.environment.contacts[{i}]")
        for sensor in self._wrench_sensors:
            if sensor is not None:
                sensor.reset()
        np.copyto(self._motor_q, self._joint_q)
        self._motor_v[:] = 0.0
        self._check_stiff_parts()

    def _sync(self) -> None:
        np.copyto(self._joint_q, self.chain.q[self._q_index])
        np.copyto(self._joint_v, self.chain.v[self._v_index])

    def _effective_inertia(self) -> np.ndarray:
        """Each actuated joint's inertia in the closed chain: 1 / its diagonal entry of the
        constrained inverse inertia, probed with a unit effort at the present state."""
        chain = self.chain
        zero = np.zeros(chain.model.nv)
        base = chain.acceleration(chain.q, chain.v, zero)[self._v_index].copy()
        inertia = np.empty(self.n_actuators)
        for i, v_index in enumerate(self._v_indices):
            unit = zero.copy()
            unit[v_index] = 1.0
            inertia[i] = 1.0 / (chain.acceleration(chain.q, chain.v, unit)[v_index] - base[i])
        return inertia

    def _check_stiff_parts(self) -> None:
        """Refuse parts whose stiff modes the substep cannot integrate, each scaled by the
        joint's effective inertia J: friction's bristle spring sqrt(sigma0 / J) (the split
        integrates it like a Verlet step: w h < 2) and its damping -dF/dv / J (a real mode:
        |R| < 1); a transmission's two-mass mode -rate/2 +- i sqrt(w^2 - rate^2/4) (|R| < 1)."""
        parts = self.parts
        if parts.friction is None and parts.transmission is None:
            return
        h = self.chain.config.max_substep_s
        inertia = self._effective_inertia()
        names = self.mechanism.actuator_names
        if parts.friction is not None:
            omega, rate = parts.friction.stiffness_bound(inertia)
            for i, name in enumerate(names):
                if omega[i] * h >= 2.0 or rk2_amplification(-h * rate[i]) >= 1.0:
                    raise ConfigError(
                        f"plant.friction: {name}'s bristles (stiffness mode {omega[i]:.4g} "
                        f"rad/s, damping mode {rate[i]:.4g} 1/s over its effective inertia "
                        f"{inertia[i]:.4g}) are unstable at max_substep_s = {h:g} s: need "
                        "w h < 2 and rate h < 2 (soften the bristles or shorten the substep)")
        if parts.transmission is not None:
            omega, rate = parts.transmission.stiffness_bound(inertia)
            for i, name in enumerate(names):
                mode = -0.5 * rate[i] + cmath.sqrt(0.25 * rate[i] ** 2 - omega[i] ** 2)
                if rk2_amplification(h * mode) >= 1.0:
                    raise ConfigError(
                        f"plant.transmission: {name}'s two-mass mode {mode:.4g} 1/s is "
                        f"unstable at max_substep_s = {h:g} s (|R(h lambda)| = "
                        f"{rk2_amplification(h * mode):.4f} >= 1): add damping, soften the "
                        "spring or shorten the substep")

    # -- integration ----------------------------------------------------------------------------
    def _advance_exact(self, dt_s: float) -> None:
        motor_v = self._motor_v if self.parts.transmission is not None else self._joint_v
        self.actuators.advance(motor_v, dt_s)
        if self.parts.friction is not None:
            self.parts.friction.set_position(self._joint_q)  # the table form's level
            self.parts.friction.advance(self._joint_v, dt_s)

    def _force(self, t_s: float, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> None:
        """The generalized force at a midpoint stage: called first at the substep's start,
        then at its midpoint (`ClosedChain.step`), in that order."""
        tau.fill(0.0)
        np.copyto(self._stage_v, v[self._v_index])
        transmission = self.parts.transmission
        if transmission is None:
            tau[self._v_index] = self._applied
        else:
            motor_q, motor_v = self._motor_q, self._motor_v
            if not self._first_stage:  # the midpoint: qm + h/2 vm, vm + h/2 am
                motor_q, motor_v = self._motor_q_mid, self._motor_v_mid
                np.multiply(self._motor_v, 0.5 * self._h, out=motor_q)
                motor_q += self._motor_q
                np.multiply(self._motor_a, 0.5 * self._h, out=motor_v)
                motor_v += self._motor_v
            np.copyto(self._stage_q, q[self._q_index])
            coupling = transmission.coupling(motor_q, motor_v, self._stage_q, self._stage_v)
            tau[self._v_index] = coupling
            np.subtract(self._applied, coupling, out=self._motor_a)
            self._motor_a /= transmission.motor_inertia
        self._first_stage = not self._first_stage
        if self.parts.friction is not None:
            tau[self._v_index] += self.parts.friction.effort(self._stage_v)
        for wrench in self._wrenches:
            wrench.add_to(t_s, q, tau)
        for contact in self._contacts:
            contact.add_to(q, v, tau)

    def _advance_motor_sides(self) -> None:
        """qm += h vm(mid), vm += h am(mid): the midpoint rule's last stage."""
        h = self._h
        self._motor_q += h * self._motor_v_mid
        self._motor_v += h * self._motor_a

    def step(self, u: np.ndarray, dt_s: float) -> None:
        """Integrate one control period with the command ``u`` held.

        Raises:
            EndStopError: An actuated joint reached an end stop (the state stays there).
            RatingError: A rating was exceeded under the ``stop`` policy.
        """
        chain = self.chain
        self._sampled = False
        n, h = chain.substeps(dt_s)
        self.actuators.latch(u)
        half = 0.5 * h
        t = self._time_s
        force = self._force if self._stage_dependent else None
        exact = self._exact_parts
        self._h = h
        for i in range(n):
            if exact:
                self._advance_exact(half)
            np.copyto(self._applied, self.actuators.effort)
            if force is None:
                chain.tau[self._v_index] = self._applied
            self._first_stage = True
            chain.step(t + i * h, h, force, measure_gap=i == 0)
            if self.parts.transmission is not None:
                self._advance_motor_sides()
            if exact:
                self._sync()
                self._advance_exact(half)
        if not exact:
            self._sync()
        self._time_s = t + dt_s
        for contact in self._contacts:
            contact.law.check_limit()
        ratings = self.parts.ratings
        if ratings is not None:
            np.multiply(self._joint_v, self._ratio, out=self._actuator_v)
            if ratings.check(self._time_s, self._actuator_v, self.actuators.current,
                             self.actuators.voltage):
                self._events.append(ratings.message())
        check_end_stops(self.mechanism.actuator_names, self._joint_q, self._joint_lower,
                        self._joint_upper, self._joint_units)

    # -- outputs --------------------------------------------------------------------------------
    def _sensor_wrench(self) -> np.ndarray:
        """The force/torque sensors' exact reading at the present state (one more constraint
        dynamics and Newton-Euler pass, once per sample)."""
        assert self.sensors is not None
        chain = self.chain
        tau = np.zeros(chain.model.nv)
        self._force(self._time_s, chain.q, chain.v, tau)
        a = chain.acceleration(chain.q, chain.v, tau).copy()
        force = chain.data.lambda_c.copy()
        pin.forwardKinematics(chain.model, self.sensors.data, chain.q)
        external = [(w.joint_id, w.joint_force(self.sensors.data)) for w in self._wrenches]
        for contact in self._contacts:
            external += contact.joint_forces(self.sensors.data)
        return self.sensors.read(chain.q, chain.v, a, force, external)

    def _processing(self, parts: PlantParts) -> list[WrenchSensor | None]:
        """Each force sensor's measurement processing: its frame in the joint, and the
        distal mass and centre of mass its tare removes."""
        out: list[WrenchSensor | None] = []
        model = self.chain.model
        for (name, _), config, joint_id in zip(parts.force_sensors, parts.sensor_configs or
                                               [None] * len(parts.force_sensors),
                                               self.sensors.joint_ids if self.sensors else ()):
            if config is None:
                out.append(None)
                continue
            frame = _frame_id(model, config.frame,
                              f"plant.sensors.force_torque.{name}.frame")
            if model.frames[frame].parentJoint != joint_id:
                raise ConfigError(f"plant.sensors.force_torque.{name}.frame: frame "
                                  f"{config.frame!r} is not on the sensor's joint")
            mass, com = subtree_mass_com(model, model.createData(), joint_id)
            out.append(WrenchSensor(config, model.frames[frame].placement, mass, com,
                                    model.gravity.linear))
        return out

    def measure(self) -> Measurement:
        """What the sensors give now: encoder positions in actuator units, and the drives'
        velocity and current and the force sensors where configured (arrays reused).

        The sensors sample once per state: asking again before the next step or reset
        returns the same reading (and draws no new noise), so how often a caller asks cannot
        change a run."""
        parts, m = self.parts, self._measurement
        if self._sampled:
            return m
        self._sampled = True
        on_motor = parts.transmission is not None and parts.encoder_on_motor
        np.subtract(self._motor_q if on_motor else self._joint_q, self._home,
                    out=self._actuator_q)
        self._actuator_q *= self._ratio
        m.position = parts.encoder.read(self._actuator_q)
        if parts.drive_velocity is not None and m.velocity is not None:
            np.multiply(self._motor_v if on_motor else self._joint_v, self._ratio,
                        out=self._actuator_v)
            np.copyto(m.velocity, parts.drive_velocity.read(self._actuator_v))
        if parts.drive_current is not None and m.current is not None:
            np.copyto(m.current, parts.drive_current.read(self.actuators.current))
        if self.sensors is not None and m.wrench is not None:
            exact = self._sensor_wrench()
            data = self.sensors.data
            for i, (sensor, joint) in enumerate(zip(self._wrench_sensors,
                                                    self.sensors.joint_ids)):
                part = exact[6 * i:6 * i + 6]
                m.wrench[6 * i:6 * i + 6] = part if sensor is None else \
                    sensor.read(part, data.oMi[joint].rotation)
        return m

    def truth(self) -> Truth:
        """Exact task pose and velocity, actuator state and effort, loop-closure gap and
        forces, motor currents, environment and sensor wrenches."""
        chain = self.chain
        X, X_dot = self.mechanism.task_from_state(chain.q, chain.v)
        current = self.actuators.current
        return Truth(
            task_position=X,
            task_velocity=X_dot,
            actuator_position=self._ratio * (self._joint_q - self._home),
            actuator_velocity=self._ratio * self._joint_v,
            actuator_effort=self._applied.copy(),
            loop_closure_gap_m=chain.max_gap_m,
            motor_current=current.copy() if current is not None else np.zeros(0),
            internal_force=chain.constraint_force.copy(),
            environment_wrench=np.concatenate(
                [w.wrench for w in self._wrenches] + [c.wrench for c in self._contacts])
            if self._wrenches or self._contacts else np.zeros(0),
            sensor_wrench=self._sensor_wrench().copy() if self.sensors else np.zeros(0),
        )

    @property
    def joint_coordinate_names(self) -> tuple[str, ...]:
        """One name per velocity coordinate of the chain, active and passive joints alike:
        a one-DoF joint's own name, ``<joint>/<k>`` for the k-th coordinate of a multi-DoF
        one (universal, translation, free flyer)."""
        model = self.chain.model
        names: list[str] = []
        for joint, name in zip(model.joints[1:], list(model.names)[1:]):
            names += [name] if joint.nv == 1 else [f"{name}/{k}" for k in range(joint.nv)]
        return tuple(names)

    def mechanism_view(self) -> MechanismView:
        """The links, named frames and obstacles at the present exact state, for display
        only (its own kinematics buffer, built on the first call)."""
        if self._viewer is None:
            obstacles = [SphereObstacle(c.body, c.centre, c.config.radius_m)
                         for c in self._contacts]
            self._viewer = MechanismViewer(self.chain.model, self.mechanism.constraints,
                                           obstacles)
        return self._viewer.view(self.chain.q)

    def joint_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Exact position and velocity of every joint coordinate (`joint_coordinate_names`),
        for display only: the position is Pinocchio's difference from the neutral
        configuration (the joint value itself for one-DoF joints, universal and translation
        joints; the SE(3) log for a free flyer) [m or rad], the velocity the chain's
        [m/s or rad/s]."""
        chain = self.chain
        return pin.difference(chain.model, self._neutral_q, chain.q), chain.v.copy()

    @property
    def max_loop_closure_gap_m(self) -> float:
        """Largest loop-closure gap over every sample so far, the present state included [m]
        (every step measures its start state on the way; only this one needs a kinematics
        pass)."""
        return max(self.chain.max_gap_m, self.chain.loop_closure_gap())

    def summary(self) -> dict[str, str]:
        """The ratings' end-of-run figures (steps over, peak ratio, its actuator)."""
        if self.parts.ratings is None:
            return {}
        return {key: str(value) for key, value in self.parts.ratings.summary().items()}

    def pop_events(self) -> list[str]:
        """Ratings first exceeded under the ``warn`` policy since the last call."""
        events, self._events = self._events, []
        return events
