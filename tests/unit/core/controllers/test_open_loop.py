"""Open-loop identification signals (constant, step, chirp, PRBS): laws, PRBS sequence,
config round trip and the refused configurations."""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.controllers.open_loop import OpenLoopController, prbs_bits
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.types import Measurement, Reference

# The laws read only the actuator names of the robot (planar2dof's here).
ROBOT = SimpleNamespace(name="planar2dof", n_actuators=2, actuator_names=("d1", "d3"))
TS = 5e-4
Q = np.array([0.0795, 0.1395])
PRBS = {"signal": "prbs", "offset": [0.5, -1.0], "amplitude": [2.0, 0.25],
        "prbs_bit_s": [1e-3, 2e-3], "prbs_seed": [1, 300]}


def reference() -> Reference:
    return Reference(position=Q.copy(), velocity=np.zeros(2), acceleration=np.zeros(2))


def commands(gains: dict[str, Any], times: list[float] | np.ndarray) -> np.ndarray:
    """The commands of a fresh controller updated at ``times`` (increasing), one row each."""
    controller = build_controller("open_loop", ROBOT, gains, TS)
    return np.array([controller.update(float(t), Measurement(position=Q.copy()),
                                       reference()).copy() for t in times])


def test_constant_is_the_offset_at_all_times() -> None:
    """constant: u = offset, from t = 0 on, whatever the encoder reads."""
    controller = build_controller("open_loop", ROBOT, {"signal": "constant",
                                                       "offset": [1.0, -0.5]}, TS)
    for k, q in enumerate([Q, Q + 1e-3, Q - 2e-3]):
        u = controller.update(k * 0.01, Measurement(position=q.copy()), reference())
        assert_allclose(u, [1.0, -0.5], rtol=0.0, atol=0.0)


def test_step_switches_at_its_instant_to_within_a_nanosecond() -> None:
    """step: offset before step_time_s, offset + amplitude from it on; stamps are whole
    nanoseconds, so 0.5 ns before the step counts as on it and 2 ns before as before it."""
    gains = {"signal": ["step", "step"], "offset": [0.2, 0.0], "amplitude": [1.5, -3.0],
             "step_time_s": [0.0035, 0.001]}
    times = [0.0, 0.0005, 0.001, 0.0035 - 2e-9, 0.0035 - 5e-10, 0.0035, 0.004]
    assert_allclose(commands(gains, times),
                    [[0.2, 0.0], [0.2, 0.0], [0.2, -3.0], [0.2, -3.0], [1.7, -3.0],
                     [1.7, -3.0], [1.7, -3.0]], rtol=0.0, atol=1e-15)


def test_chirp_follows_the_linear_sweep_and_holds_f1() -> None:
    """chirp f0 = 2 Hz -> f1 = 10 Hz over 0.5 s, A = 3, offset 1: phi(0.125 s) = 0.75 pi,
    phi(0.25 s) = 2 pi, phi(0.5 s) = 6 pi, then phi(0.53125 s) = 6 pi + 2 pi 10 * 0.03125."""
    gains = {"signal": "chirp", "offset": 1.0, "amplitude": 3.0, "f0_hz": 2.0, "f1_hz": 10.0,
             "chirp_duration_s": 0.5}
    u = commands(gains, [0.0, 0.125, 0.25, 0.5, 0.53125])[:, 0]
    expected = [1.0, 1.0 + 3.0 * math.sin(0.75 * math.pi), 1.0, 1.0,
                1.0 + 3.0 * math.sin(0.625 * math.pi)]
    assert_allclose(u, expected, rtol=0.0, atol=1e-12)


def test_chirp_phase_and_frequency_are_continuous_at_the_end_of_the_sweep() -> None:
    """Around T the command moves as a 10 Hz sine (f1) on both sides: no phase jump."""
    gains = {"signal": "chirp", "offset": 0.0, "amplitude": 1.0, "f0_hz": 2.0, "f1_hz": 10.0,
             "chirp_duration_s": 0.5}
    h = 1e-6
    u = commands(gains, [0.5 - h, 0.5, 0.5 + h])[:, 0]
    # phi(T) = 6 pi, so u ~ sin(2 pi f1 (t - T)) on either side of T.
    assert_allclose(u, np.sin(2.0 * math.pi * 10.0 * np.array([-h, 0.0, h])), rtol=0.0,
                    atol=1e-10)


def test_prbs_bits_follow_the_stated_recurrence_from_the_seed() -> None:
    """Seed 1: b_0..b_8 = 1, 0, ..., 0, then b_k+9 = b_k+5 XOR b_k gives 1000000001000100011."""
    assert "".join(map(str, prbs_bits(1)[:19].tolist())) == "1000000001000100011"
    assert prbs_bits(300)[:9].tolist() == [(300 >> i) & 1 for i in range(9)]


@pytest.mark.parametrize("seed", [1, 300, 511])
def test_prbs_is_maximal_length_and_balanced(seed: int) -> None:
    """One period is 511 bits with 256 ones and 255 zeros; the recurrence holds across the
    wrap (so it repeats) and every nonzero 9-bit state occurs once (so no shorter period)."""
    bits = prbs_bits(seed)
    assert bits.shape == (511,)
    assert int(np.sum(bits)) == 256
    k = np.arange(511)
    assert np.array_equal(bits[(k + 9) % 511], bits[(k + 5) % 511] ^ bits[k])
    states = {int(sum(int(bits[(i + j) % 511]) << j for j in range(9))) for i in range(511)}
    assert states == set(range(1, 512))


def test_prbs_command_is_offset_plus_minus_amplitude_per_bit() -> None:
    """u = offset + amplitude (2 b_k - 1), k = floor(t / bit time) mod 511, per actuator."""
    k = np.arange(0, 2400)  # 1.2 s: past one period (0.511 s) of the 1 ms bits of d1
    u = commands(PRBS, k * TS)
    b1 = prbs_bits(1)[(k // 2) % 511]  # 1 ms bits = 2 samples of 0.5 ms
    b3 = prbs_bits(300)[(k // 4) % 511]  # 2 ms bits = 4 samples
    assert_allclose(u[:, 0], 0.5 + 2.0 * (2 * b1 - 1), rtol=0.0, atol=0.0)
    assert_allclose(u[:, 1], -1.0 + 0.25 * (2 * b3 - 1), rtol=0.0, atol=0.0)
    assert set(np.unique(u[:, 0]).tolist()) == {-1.5, 2.5}


def test_prbs_bit_edges_on_control_instants_survive_rounding() -> None:
    """With one bit per 10 kHz sample, sample k (t = k * 100000 ns * 1e-9) gets bit k mod 511,
    also where t / bit time rounds below an integer (k = 173: 172.99999999999997)."""
    k = np.arange(0, 1200)
    u = commands({**PRBS, "prbs_bit_s": 1e-4}, k * 100000 * 1e-9)
    assert_allclose(u[:, 0], 0.5 + 2.0 * (2 * prbs_bits(1)[k % 511] - 1), rtol=0.0, atol=0.0)


def test_prbs_depends_on_t_alone_and_repeats_after_511_bits() -> None:
    """Sampled at 10 kHz, at 2 kHz, or first called at t, the command at t is the same; and
    u(t + 511 bit times) = u(t)."""
    fast = commands(PRBS, np.arange(0, 5000) * 1e-4)[::5]
    slow = commands(PRBS, np.arange(0, 1000) * 5e-4)
    assert_allclose(fast, slow, rtol=0.0, atol=0.0)
    for t in (0.1235, 0.4):
        assert_allclose(commands(PRBS, [t]), commands(PRBS, [t + 511 * 2e-3]), rtol=0.0,
                        atol=0.0)
        assert_allclose(commands(PRBS, [t])[0], slow[round(t / 5e-4)], rtol=0.0, atol=0.0)


def test_prbs_is_deterministic_from_its_seed() -> None:
    """The same seed gives the same command; another seed a shifted copy of the sequence."""
    t = np.arange(0, 1022) * 1e-3
    gains = {**PRBS, "prbs_bit_s": 1e-3}
    first, again = commands(gains, t), commands(gains, t)
    assert_allclose(first, again, rtol=0.0, atol=0.0)
    other = commands({**gains, "prbs_seed": [2, 300]}, t)
    assert not np.array_equal(first[:, 0], other[:, 0])
    shifts = [s for s in range(511) if np.array_equal(np.roll(prbs_bits(1), -s), prbs_bits(2))]
    assert len(shifts) == 1


def test_config_round_trips_through_a_flat_ros_parameter_mapping() -> None:
    """config_from_mapping(config_to_mapping(c)) == c, and the mapping holds only flat lists of
    one type each (strings, floats, ints), as ROS array parameters need."""
    gains = {"signal": ["chirp", "prbs"], "offset": [0.1, -0.2], "amplitude": [1.0, 0.5],
             "f0_hz": 1.5, "f1_hz": [40.0, 1.0], "chirp_duration_s": 0.2, "prbs_bit_s": 2.5e-3,
             "prbs_seed": [1, 77]}
    config = OpenLoopController.config_from_mapping(gains, "g", ROBOT)
    mapping = OpenLoopController.config_to_mapping(config)
    assert OpenLoopController.config_from_mapping(mapping, "g", ROBOT) == config
    assert mapping["signal"] == ["chirp", "prbs"]
    assert mapping["prbs_seed"] == [1, 77]
    assert mapping["f1_hz"] == [40.0, 1.0]
    for key, value in mapping.items():
        assert isinstance(value, list) and len(value) == 2, key
        assert len({type(v) for v in value}) == 1, key
        assert type(value[0]) in (str, float, int), key


def test_the_measurement_is_validated_but_not_used() -> None:
    """A NaN encoder reading or a repeated time is refused (the shared input checks)."""
    controller = build_controller("open_loop", ROBOT, {"signal": "constant", "offset": 1.0}, TS)
    with pytest.raises(ControllerInputError, match="NaN"):
        controller.update(0.0, Measurement(position=np.array([np.nan, 0.1])), reference())
    controller.update(0.0, Measurement(position=Q.copy()), reference())
    with pytest.raises(ControllerInputError, match="time must increase"):
        controller.update(0.0, Measurement(position=Q.copy()), reference())


CHIRP = {"signal": "chirp", "amplitude": 1.0, "f0_hz": 1.0, "f1_hz": 5.0,
         "chirp_duration_s": 1.0}


@pytest.mark.parametrize(("gains", "match"), [
    ({"offset": 1.0}, r"open_loop\.gains\.signal: missing"),
    ({"signal": "sine", "offset": 1.0}, r"open_loop\.gains\.signal: unknown signal 'sine'"),
    ({"signal": [["step"], "step"], "offset": 1.0}, r"open_loop\.gains\.signal: unknown signal"),
    ({"signal": ["constant"] * 3, "offset": 1.0}, r"open_loop\.gains\.signal: expected 1 or 2"),
    ({"signal": 3, "offset": 1.0}, r"open_loop\.gains\.signal: expected 1 or 2"),
    ({"signal": "constant"}, r"open_loop\.gains\.offset: missing \(the constant signal of d1"),
    ({"signal": ["constant", "step"], "offset": 0.0, "amplitude": 1.0},
     r"open_loop\.gains\.step_time_s: missing \(the step signal of d3"),
    ({"signal": "constant", "offset": [1.0, 2.0, 3.0]},
     r"open_loop\.gains\.offset: expected 1 or 2 values, got 3"),
    ({"signal": "step", "amplitude": 1.0, "step_time_s": -0.1},
     r"open_loop\.gains\.step_time_s: must be >= 0"),
    ({**CHIRP, "f0_hz": 0.0}, r"open_loop\.gains\.f0_hz: must be > 0"),
    ({**CHIRP, "f1_hz": [5.0, -1.0]}, r"open_loop\.gains\.f1_hz: must be > 0"),
    ({**CHIRP, "chirp_duration_s": 0.0}, r"open_loop\.gains\.chirp_duration_s: must be > 0"),
    ({**CHIRP, "amplitude": float("nan")}, r"open_loop\.gains\.amplitude: values must be finite"),
    ({**PRBS, "prbs_bit_s": 0.0}, r"open_loop\.gains\.prbs_bit_s: must be > 0"),
    ({**PRBS, "prbs_seed": 0}, r"open_loop\.gains\.prbs_seed: must be in 1-511 \(0 leaves"),
    ({**PRBS, "prbs_seed": [1, 512]}, r"open_loop\.gains\.prbs_seed: must be in 1-511"),
    ({**PRBS, "prbs_seed": 1.5}, r"open_loop\.gains\.prbs_seed: expected integers"),
    ({**PRBS, "prbs_seed": True}, r"open_loop\.gains\.prbs_seed: expected integers"),
    ({**PRBS, "prbs_seed": [1, 2, 3]}, r"open_loop\.gains\.prbs_seed: expected 1 or 2 values"),
    ({key: value for key, value in PRBS.items() if key != "prbs_seed"},
     r"open_loop\.gains\.prbs_seed: missing \(the prbs signal of d1"),
])
def test_invalid_configurations_are_refused_naming_the_key(gains: dict[str, Any],
                                                           match: str) -> None:
    """Unknown signal, non-positive frequency, duration or bit time, seed outside 1-511, wrong
    list lengths and keys a selected signal needs: ConfigError naming where.key."""
    with pytest.raises(ConfigError, match=match):
        build_controller("open_loop", ROBOT, gains, TS)
