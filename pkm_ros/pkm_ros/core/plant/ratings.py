"""Continuous actuator ratings (speed, current, supply voltage) checked once per control step.

A rating is a limit the drive or motor must not exceed in service (unlike the drive's own
saturations, which the actuator models apply). Policy ``warn`` counts and reports the
excursions; ``stop`` raises `RatingError` at the first one.

YAML (``ratings_from_mapping``); every rating is optional, one number or one per actuator::

    policy: warn                                                # warn | stop
    speed:   {value: 57.6, unit: "rad/s", source: "..."}        # the actuator's speed unit
    current: {value: 3.4,  unit: A,       source: "..."}
    voltage: {value: 48.0, unit: V,       source: "..."}

The speed is in the actuator's own unit: at the motor (rad/s) for a DC motor, at the joint
(m/s or rad/s) otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pkm_ros.core.config import physical_per_joint
from pkm_ros.core.errors import ConfigError, RatingError

POLICIES = ("warn", "stop")


@dataclass(frozen=True)
class RatingsConfig:
    """Ratings per actuator (None: not rated), built by `ratings_from_mapping`.

    Attributes:
        policy: ``warn`` or ``stop``.
        speed: Speed ratings, > 0 [speed_unit].
        current_a: Current ratings, > 0 [A].
        voltage_v: Supply voltage ratings, > 0 [V].
        speed_unit: Unit of ``speed`` (``rad/s`` or ``m/s``), for the messages.
    """

    policy: str
    speed: np.ndarray | None
    current_a: np.ndarray | None
    voltage_v: np.ndarray | None
    speed_unit: str


def ratings_from_mapping(data: dict[str, Any], where: str, n: int,
                         speed_unit: str) -> RatingsConfig:
    """Read and validate the ratings of ``n`` actuators.

    Args:
        data: The ratings mapping (keys in the module docstring).
        where: Dotted path of ``data`` for error messages.
        n: Number of actuators.
        speed_unit: Required unit of ``speed`` (``rad/s`` or ``m/s``).

    Raises:
        ConfigError: Unknown key or policy, or a rating that is not finite and > 0, has
            another unit or no source (naming ``where.key``).
    """
    units = {"speed": speed_unit, "current": "A", "voltage": "V"}
    for key in data:
        if key != "policy" and key not in units:
            raise ConfigError(f"{where}.{key}: unknown key (known: policy, speed, current, "
                              "voltage)")
    policy = data.get("policy")
    if policy not in POLICIES:
        raise ConfigError(f"{where}.policy: expected one of {', '.join(POLICIES)}, "
                          f"got {policy!r}")
    values: dict[str, np.ndarray | None] = {}
    for key, unit in units.items():
        if key not in data:
            values[key] = None
            continue
        value = physical_per_joint(data, key, unit, where, n)
        if np.any(value <= 0.0):
            raise ConfigError(f"{where}.{key}: values must be > 0, got {value}")
        values[key] = value
    return RatingsConfig(policy=policy, speed=values["speed"], current_a=values["current"],
                         voltage_v=values["voltage"], speed_unit=speed_unit)


class RatingRecord:
    """What the monitor saw of one rating since the last reset.

    Attributes:
        name: ``speed``, ``current`` or ``voltage``.
        unit: Unit of the rating.
        rating: The rating per actuator [unit].
        steps_over: Checks at which any actuator exceeded its rating.
        peak_ratio: Largest |x| / rating seen [-] (0 before the first check).
        peak_actuator: Index of the actuator of ``peak_ratio`` (-1 before the first check).
        peak_time_s: Time of ``peak_ratio`` [s] (NaN before the first check).
        first_over_s: Time of the first excursion [s], None if none.
    """

    def __init__(self, name: str, unit: str, rating: np.ndarray) -> None:
        self.name = name
        self.unit = unit
        self.rating = rating
        self.inverse = 1.0 / rating
        self.ratio = np.zeros_like(rating)
        self.reset()

    def reset(self) -> None:
        """Forget every check."""
        self.steps_over = 0
        self.peak_ratio = 0.0
        self.peak_actuator = -1
        self.peak_time_s = float("nan")
        self.first_over_s: float | None = None


class RatingsMonitor:
    """Checks the ratings of n actuators every control step and applies the policy.

    Attributes:
        records: One `RatingRecord` per configured rating, by name.
    """

    def __init__(self, config: RatingsConfig, actuator_names: Sequence[str]) -> None:
        """Args:
            config: Validated ratings (see `ratings_from_mapping`).
            actuator_names: Actuator names in command order, for messages and the summary.
        """
        self.config = config
        self.actuator_names = tuple(actuator_names)
        self._stop = config.policy == "stop"
        ratings = (("speed", config.speed_unit, config.speed), ("current", "A", config.current_a),
                   ("voltage", "V", config.voltage_v))
        self.records = {name: RatingRecord(name, unit, value)
                        for name, unit, value in ratings if value is not None}
        for record in self.records.values():
            if record.rating.size != len(self.actuator_names):
                raise ConfigError(f"ratings.{record.name}: {record.rating.size} values for "
                                  f"{len(self.actuator_names)} actuators")
        self._speed = self.records.get("speed")
        self._current = self.records.get("current")
        self._voltage = self.records.get("voltage")
        self._new: list[str] = []  # messages of the ratings first exceeded at the last check

    def reset(self) -> None:
        """Forget every check (a new run)."""
        for record in self.records.values():
            record.reset()
        self._new.clear()

    def check(self, t_s: float, speed: np.ndarray | None, current: np.ndarray | None,
              voltage: np.ndarray | None) -> bool:
        """Check one control step.

        Args:
            t_s: Time of the sample [s].
            speed: Actuator speeds [speed_unit], None if the plant has none.
            current: Drive currents [A], None if the plant has none.
            voltage: Applied voltages [V], None if the plant has none.

        Returns:
            True when a rating is exceeded for the first time since the reset (``warn``),
            so the caller can report `message()` once; False otherwise.

        Raises:
            RatingError: A rating is exceeded under the ``stop`` policy.
        """
        if self._new:
            self._new.clear()
        first = False
        if self._speed is not None and speed is not None:
            first = self._check(self._speed, t_s, speed)
        if self._current is not None and current is not None:
            first = self._check(self._current, t_s, current) or first
        if self._voltage is not None and voltage is not None:
            first = self._check(self._voltage, t_s, voltage) or first
        return first

    def _check(self, record: RatingRecord, t_s: float, x: np.ndarray) -> bool:
        ratio = record.ratio
        np.abs(x, out=ratio)
        ratio *= record.inverse
        i = int(ratio.argmax())
        peak = float(ratio[i])
        if peak > record.peak_ratio:
            record.peak_ratio, record.peak_actuator, record.peak_time_s = peak, i, t_s
        if not peak > 1.0:
            return False
        record.steps_over += 1
        first = record.first_over_s is None
        if first:
            record.first_over_s = t_s
        if self._stop:
            raise RatingError(self._message(record, i, float(x[i]), t_s))
        if first:
            self._new.append(self._message(record, i, float(x[i]), t_s))
        return first

    def message(self) -> str:
        """The one-line messages of the ratings first exceeded at the last check, joined by
        ``; `` (empty if none)."""
        return "; ".join(self._new)

    def _message(self, record: RatingRecord, actuator: int, value: float, t_s: float) -> str:
        """One line naming the actuator, the value, the rating, its unit and the time."""
        return (f"{record.name} rating exceeded: actuator '{self.actuator_names[actuator]}' "
                f"at {value:.6g} {record.unit}, rating {record.rating[actuator]:.6g} "
                f"{record.unit}, t = {t_s:.6g} s")

    def summary(self) -> dict[str, float | int | str]:
        """Flat metrics per configured rating: ``rating_<name>_steps_over``,
        ``rating_<name>_peak_ratio`` and ``rating_<name>_peak_actuator`` (empty before the
        first check)."""
        out: dict[str, float | int | str] = {}
        for name, record in self.records.items():
            out[f"rating_{name}_steps_over"] = record.steps_over
            out[f"rating_{name}_peak_ratio"] = record.peak_ratio
            out[f"rating_{name}_peak_actuator"] = (
                self.actuator_names[record.peak_actuator] if record.peak_actuator >= 0 else "")
        return out
