"""Open-loop identification inputs: one command signal per actuator, no feedback.

Not from a seed: a tool for users who identify a plant (issue 9). Each actuator i follows
its own signal, a function of the time t [s] alone, in the robot's command unit (N, N*m or
V), with u_0 = offset:

    constant:  u(t) = u_0
    step:      u(t) = u_0 for t < t_step,  u_0 + A for t >= t_step
    chirp:     u(t) = u_0 + A sin(phi(t)),  a linear sweep from f_0 to f_1 over T:
               phi(t) = 2 pi (f_0 t + (f_1 - f_0) t^2 / (2 T))                for t <= T
               phi(t) = phi(T) + 2 pi f_1 (t - T)     for t > T (f_1 held, phase continuous)
    prbs:      u(t) = u_0 + A (2 b_k - 1),  k = floor(t / T_bit) mod 511,

with A = ``amplitude``, t_step = ``step_time_s``, f_0 = ``f0_hz``, f_1 = ``f1_hz``,
T = ``chirp_duration_s``, T_bit = ``prbs_bit_s``. b_k is the maximal-length sequence of the
9-bit Fibonacci LFSR with primitive polynomial x^9 + x^5 + 1 (ITU-T O.150 PRBS9):
b_{k+9} = b_{k+5} XOR b_k, started from b_0..b_8 = bits 0..8 of ``prbs_seed`` (1-511). Its
period is 2^9 - 1 = 511 bits with 256 ones and 255 zeros; every seed gives the same sequence,
shifted. One period is precomputed, so the command depends on t only, not on how often
``update`` is called. Stamps are whole nanoseconds: an instant within 1 ns of a step or a
bit edge counts as on it, so a step placed on a control instant starts there despite
rounding in t = k Ts.

The measurement and the reference are only checked (finite, increasing time), never used.

YAML / ROS parameters, each one value (all actuators) or one per actuator: ``signal``
(constant | step | chirp | prbs), ``offset``, ``amplitude``, ``step_time_s``, ``f0_hz``,
``f1_hz``, ``chirp_duration_s``, ``prbs_bit_s``, ``prbs_seed``. The keys a selected signal
reads are required (`SIGNAL_KEYS`: ``offset`` for constant; ``amplitude`` and the signal's own
keys for the others, whose offset defaults to 0). The keys no selected signal reads take
placeholder values (`DEFAULTS`), and `config_to_mapping` writes every key, so that each is
a ROS parameter and a signal can be switched at run time with ``ros2 param set``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import per_joint
from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.types import Measurement, Reference

PRBS_ORDER = 9
PRBS_TAP = 5  # x^9 + x^5 + 1: b_{k+9} = b_{k+5} XOR b_k
PRBS_PERIOD = 2**PRBS_ORDER - 1
TIME_TOLERANCE_S = 1e-9

# The keys each signal needs given (constant needs its offset; the others' defaults to 0).
SIGNAL_KEYS: dict[str, tuple[str, ...]] = {
    "constant": ("offset",),
    "step": ("amplitude", "step_time_s"),
    "chirp": ("amplitude", "f0_hz", "f1_hz", "chirp_duration_s"),
    "prbs": ("amplitude", "prbs_bit_s", "prbs_seed"),
}
# Values of the keys not given: the offset of a step, chirp or PRBS, and placeholders for the
# keys no selected signal reads (so that every key is a valid ROS parameter).
DEFAULTS: dict[str, float | int] = {
    "offset": 0.0, "amplitude": 0.0, "step_time_s": 0.0, "f0_hz": 1.0, "f1_hz": 1.0,
    "chirp_duration_s": 1.0, "prbs_bit_s": 1e-3, "prbs_seed": 1,
}
POSITIVE_KEYS = ("f0_hz", "f1_hz", "chirp_duration_s", "prbs_bit_s")
FLOAT_KEYS = ("offset", "amplitude", "step_time_s", *POSITIVE_KEYS)


@dataclass(frozen=True)
class ActuatorSignal:
    """The command signal of one actuator (see the module docstring for each law).

    Attributes:
        kind: ``constant``, ``step``, ``chirp`` or ``prbs``.
        offset: u_0, the command every signal is centred on [N, N*m or V].
        amplitude: A: step height, chirp amplitude, or PRBS half swing [N, N*m or V].
        step_time_s: Instant of the step [s] (>= 0).
        f0_hz: Chirp start frequency [Hz] (> 0).
        f1_hz: Chirp end frequency, held after the sweep [Hz] (> 0).
        chirp_duration_s: Duration of the sweep [s] (> 0).
        prbs_bit_s: PRBS bit time [s] (> 0).
        prbs_seed: Initial LFSR register, 1 to 511.
    """

    kind: str
    offset: float
    amplitude: float
    step_time_s: float
    f0_hz: float
    f1_hz: float
    chirp_duration_s: float
    prbs_bit_s: float
    prbs_seed: int


@dataclass(frozen=True)
class OpenLoopConfig:
    """One signal per actuator, in command order.

    Attributes:
        signals: The actuators' signals.
    """

    signals: tuple[ActuatorSignal, ...]


def prbs_bits(seed: int) -> np.ndarray:
    """One period (511 bits) of the PRBS9 sequence b_k started from ``seed`` (1-511, as the
    config checks), as 0/1 ints."""
    bits = [(seed >> i) & 1 for i in range(PRBS_ORDER)]
    for k in range(PRBS_PERIOD - PRBS_ORDER):
        bits.append(bits[k + PRBS_TAP] ^ bits[k])
    return np.array(bits, dtype=int)


def signal_law(signal: ActuatorSignal) -> Callable[[float], float]:
    """The command u(t) of ``signal`` as a function of t [s]."""
    u0, a = signal.offset, signal.amplitude
    if signal.kind == "constant":
        return lambda t: u0
    if signal.kind == "step":
        t_step = signal.step_time_s - TIME_TOLERANCE_S
        return lambda t: u0 + a if t >= t_step else u0
    if signal.kind == "chirp":
        f0, f1, T = signal.f0_hz, signal.f1_hz, signal.chirp_duration_s
        phase_T = 2.0 * math.pi * T * 0.5 * (f0 + f1)

        def chirp(t: float) -> float:
            if t <= T:
                return u0 + a * math.sin(2.0 * math.pi * (f0 * t + (f1 - f0) * t * t / (2.0 * T)))
            return u0 + a * math.sin(phase_T + 2.0 * math.pi * f1 * (t - T))

        return chirp
    levels = [u0 + a * (2 * b - 1) for b in prbs_bits(signal.prbs_seed).tolist()]
    bit_s = signal.prbs_bit_s
    return lambda t: levels[math.floor((t + TIME_TOLERANCE_S) / bit_s) % PRBS_PERIOD]


def _signal_kinds(data: dict[str, Any], where: str, n: int) -> list[str]:
    """``signal``: one name (all actuators) or n names, each a key of SIGNAL_KEYS."""
    if "signal" not in data:
        raise ConfigError(f"{where}.signal: missing (one of {', '.join(SIGNAL_KEYS)})")
    raw = data["signal"]
    kinds = [raw] if isinstance(raw, str) else raw
    if not isinstance(kinds, (list, tuple)) or len(kinds) not in (1, n):
        raise ConfigError(f"{where}.signal: expected 1 or {n} signal names, got {raw!r}")
    for kind in kinds:
        if not isinstance(kind, str) or kind not in SIGNAL_KEYS:
            raise ConfigError(f"{where}.signal: unknown signal {kind!r} (known: "
                              f"{', '.join(SIGNAL_KEYS)})")
    return list(kinds) * (n // len(kinds))


def _seeds(data: dict[str, Any], where: str, n: int) -> list[int]:
    """``prbs_seed``: one integer (all actuators) or n integers, each in 1-511."""
    raw = data.get("prbs_seed", DEFAULTS["prbs_seed"])
    seeds = list(raw) if isinstance(raw, (list, tuple)) else [raw]
    if len(seeds) not in (1, n):
        raise ConfigError(f"{where}.prbs_seed: expected 1 or {n} values, got {len(seeds)}")
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise ConfigError(f"{where}.prbs_seed: expected integers, got {raw!r}")
        if not 0 < seed <= PRBS_PERIOD:
            raise ConfigError(f"{where}.prbs_seed: must be in 1-{PRBS_PERIOD} (0 leaves the "
                              f"LFSR register at zero), got {raw!r}")
    return [int(seed) for seed in seeds] * (n // len(seeds))


class OpenLoopController(Controller[OpenLoopConfig]):
    """Open-loop command signals per actuator (constant, step, chirp, PRBS), no feedback.

    The laws depend on t alone: besides the base class's time check there is no state, so
    ``reset`` is the base class's.
    """

    scheme = "open_loop"
    gain_keys = ("signal", *FLOAT_KEYS, "prbs_seed")
    drives_subsets = True  # one signal per actuator: any subset of them
    _laws: tuple[Callable[[float], float], ...]  # per actuator, set by set_config

    @classmethod
    def config_from_mapping(cls, data: dict[str, Any], where: str,
                            robot: Robot) -> OpenLoopConfig:
        cls.check_gain_keys(data, where)
        n = robot.n_actuators
        kinds = _signal_kinds(data, where, n)
        for name, kind in zip(robot.actuator_names, kinds):
            for key in SIGNAL_KEYS[kind]:
                if key not in data:
                    raise ConfigError(f"{where}.{key}: missing (the {kind} signal of {name} "
                                      "needs it)")
        values = {key: per_joint(data, key, where, n, minimum=None, default=DEFAULTS[key])
                  for key in FLOAT_KEYS}
        if np.any(values["step_time_s"] < 0.0):
            raise ConfigError(f"{where}.step_time_s: must be >= 0, got {data['step_time_s']!r}")
        for key in POSITIVE_KEYS:
            if np.any(values[key] <= 0.0):
                raise ConfigError(f"{where}.{key}: must be > 0, got {data[key]!r}")
        seeds = _seeds(data, where, n)
        return OpenLoopConfig(tuple(
            ActuatorSignal(kind=kinds[i], **{key: float(v[i]) for key, v in values.items()},
                           prbs_seed=seeds[i])
            for i in range(n)))

    @staticmethod
    def config_to_mapping(config: OpenLoopConfig) -> dict[str, Any]:
        signals = config.signals
        return {
            "signal": [s.kind for s in signals],
            **{key: [float(getattr(s, key)) for s in signals] for key in FLOAT_KEYS},
            "prbs_seed": [s.prbs_seed for s in signals],
        }

    def set_config(self, config: OpenLoopConfig) -> None:
        """Replace the signals (already validated) and precompute their laws."""
        super().set_config(config)
        self._laws = tuple(signal_law(signal) for signal in config.signals)

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """Command u(t) per actuator [N, N*m or V]; the inputs are only validated."""
        self._step_period(t, measurement, reference)
        for i, law in enumerate(self._laws):
            self._u[i] = law(t)
        return self._u


CONTROLLER = OpenLoopController
