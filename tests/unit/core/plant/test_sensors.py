"""Encoders (quantization, seeded noise, YAML resolution arithmetic) and drive signals."""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.sensors import (
    DriveSignal,
    Encoder,
    drive_signal_from_mapping,
    encoder_from_mapping,
)

SRC = "encoder datasheet"


def entry(value: Any, unit: str) -> dict[str, Any]:
    """A {value, unit, source} entry."""
    return {"value": value, "unit": unit, "source": SRC}


def test_default_encoder_reads_bit_for_bit_like_the_old_one() -> None:
    """Without noise the reading is exactly rint(position / resolution) * resolution (the
    previous Encoder), for the shipped resolutions, ties and large positions."""
    rng = np.random.default_rng(0)
    for resolution in (np.full(6, 2.0 * math.pi / 20480000.0), np.full(4, 3.07e-7),
                       np.full(2, 2e-7), np.array([1e-3, 2e-7, 5e-9])):
        encoder = Encoder(resolution)
        n = resolution.size
        positions = [rng.normal(0.0, 1.0, n), rng.normal(0.0, 1e-6, n),
                     np.full(n, 2.5) * resolution, np.full(n, -3.5) * resolution,
                     rng.uniform(-1e3, 1e3, n)]
        for position in positions:
            assert np.array_equal(encoder.read(position), np.rint(position / resolution)
                                  * resolution)


def test_encoders_with_one_seed_read_identically_and_reset_replays() -> None:
    """Two noisy encoders with the same seed give the same readings; another seed differs;
    reset() replays the sequence."""
    resolution = np.full(3, 1e-6)
    a, b = Encoder(resolution, noise_counts=0.7, seed=5), Encoder(resolution, noise_counts=0.7,
                                                                  seed=5)
    c = Encoder(resolution, noise_counts=0.7, seed=6)
    position = np.array([1e-3, -2e-3, 0.0])
    first = [a.read(position).copy() for _ in range(50)]
    assert all(np.array_equal(x, b.read(position)) for x in first)
    assert not all(np.array_equal(x, c.read(position)) for x in first)
    a.reset()
    assert all(np.array_equal(x, a.read(position)) for x in first)


def test_encoder_noise_has_the_configured_rms_in_whole_counts() -> None:
    """At positions on a count, noise of 3 counts RMS reads whole counts with mean 0 and RMS
    sqrt(3^2 + 1/12) (Gaussian plus rounding, Sheppard)."""
    resolution = np.array([1e-6, 2e-6, 5e-7, 1e-5, 1e-6, 1e-6, 4e-6, 1e-7])
    encoder = Encoder(resolution, noise_counts=3.0, seed=1)
    position = np.arange(8) * 17.0 * resolution
    counts = np.array([encoder.read(position) / resolution for _ in range(4000)])
    deviation = counts - np.arange(8) * 17.0
    assert_allclose(deviation, np.rint(deviation), atol=1e-6)
    assert abs(deviation.mean()) < 0.05
    assert_allclose(deviation.std(), math.sqrt(9.0 + 1.0 / 12.0), rtol=0.02)


def test_per_actuator_noise_only_affects_its_actuator() -> None:
    """noise_counts [0, 2] leaves the first encoder exact and dithers the second."""
    encoder = Encoder(np.array([1e-6, 1e-6]), noise_counts=np.array([0.0, 2.0]), seed=2)
    readings = np.array([encoder.read(np.array([3.3e-6, 3.3e-6])).copy() for _ in range(200)])
    assert np.all(readings[:, 0] == 3e-6)
    assert readings[:, 1].std() > 1e-6


def test_rotary_resolution_from_periods_and_interpolation() -> None:
    """5000 periods/rev interpolated x4096 is 2 pi / 20480000 rad per count."""
    data = {"periods": entry(5000, "1/rev"), "interpolation": entry([4096, 4], "1"),
            "noise_counts": entry(0.5, "1"), "seed": 9}
    config = encoder_from_mapping(data, "robot.encoder", 2, "rad")
    assert_allclose(config.resolution, [2 * math.pi / 20480000.0, 2 * math.pi / 20000.0],
                    rtol=1e-15)
    assert_allclose(config.noise_counts, [0.5, 0.5], rtol=0)
    assert config.seed == 9
    encoder = Encoder.from_config(config)
    assert encoder.seed == 9 and np.array_equal(encoder.resolution, config.resolution)


def test_linear_resolution_from_periods_per_metre_or_given() -> None:
    """A 20 um scale (50000 periods/m) interpolated x4000 is 5 nm; a given resolution is read
    as is; noise defaults to 0 and seed to 0."""
    scale = {"periods": entry(50000.0, "1/m"), "interpolation": entry(4000, "1")}
    assert_allclose(encoder_from_mapping(scale, "e", 3, "m").resolution, [5e-9] * 3,
                    rtol=1e-15)
    given = encoder_from_mapping({"resolution": entry([2e-7, 1e-7], "m")}, "e", 2, "m")
    assert_allclose(given.resolution, [2e-7, 1e-7], rtol=0)
    assert np.all(given.noise_counts == 0.0) and given.seed == 0


@pytest.mark.parametrize(("data", "message"), [
    ({"resolution": entry(1e-6, "rad"), "periods": entry(5000, "1/rev")},
     "enc: give either resolution or periods with interpolation"),
    ({}, "enc: give either resolution or periods"),
    ({"resolution": entry(1e-6, "rad"), "interpolation": entry(4, "1")},
     "enc.interpolation: only with periods"),
    ({"periods": entry(5000, "1/rev")}, "enc.interpolation: missing"),
    ({"periods": entry(0, "1/rev"), "interpolation": entry(4, "1")},
     "enc.periods: values must be > 0"),
    ({"periods": entry(5000, "1/rev"), "interpolation": entry(0, "1")},
     "enc.interpolation: values must be > 0"),
    ({"periods": entry(5000, "1/m"), "interpolation": entry(4, "1")},
     "enc.periods.unit: expected '1/rev', got '1/m'"),
    ({"resolution": entry(0.0, "rad")}, "enc.resolution: values must be > 0"),
    ({"resolution": entry(float("nan"), "rad")}, "enc.resolution.value: values must be finite"),
    ({"resolution": entry(1e-6, "m")}, "enc.resolution.unit: expected 'rad'"),
    ({"resolution": {"value": 1e-6, "unit": "rad"}}, "enc.resolution.source"),
    ({"resolution": entry(1e-6, "rad"), "noise_counts": entry(-0.1, "1")},
     "enc.noise_counts.value: values must be >= 0"),
    ({"resolution": entry(1e-6, "rad"), "noise": entry(0.1, "1")}, "enc.noise: unknown key"),
    ({"resolution": entry(1e-6, "rad"), "seed": -1}, "enc.seed: expected an integer >= 0"),
    ({"resolution": entry(1e-6, "rad"), "seed": 1.5}, "enc.seed: expected an integer >= 0"),
    ({"resolution": entry(1e-6, "rad"), "seed": True}, "enc.seed: expected an integer >= 0"),
])
def test_bad_encoder_settings_are_refused(data: dict[str, Any], message: str) -> None:
    """Both or neither way of giving the resolution, a stray or missing interpolation, zero
    or NaN values, negative noise, wrong units, a missing source, an unknown key and a bad
    seed raise ConfigError naming the field."""
    with pytest.raises(ConfigError, match=re.escape(message)):
        encoder_from_mapping(data, "enc", 2, "rad")


def test_encoder_constructor_refuses_bad_noise() -> None:
    """Negative noise or a wrong number of noise values is a configuration error."""
    with pytest.raises(ConfigError, match="noise_counts must be finite and >= 0"):
        Encoder(np.full(2, 1e-6), noise_counts=-1.0)
    with pytest.raises(ConfigError, match="expected 1 or 2 values"):
        Encoder(np.full(2, 1e-6), noise_counts=np.ones(3))


def test_drive_signal_is_exact_by_default_in_its_own_buffer() -> None:
    """Without resolution or noise the reading equals x, in a buffer distinct from x."""
    signal = DriveSignal(n=3)
    x = np.array([0.123456789, -2.0, 1e-9])
    reading = signal.read(x)
    assert np.array_equal(reading, x) and reading is not x
    assert signal.read(np.zeros(3)) is reading


def test_drive_signal_quantizes_to_its_resolution() -> None:
    """With a resolution the reading is rint(x / q) * q per signal."""
    signal = DriveSignal(np.array([1e-3, 1e-2, 0.5]), n=3)
    x = np.array([0.0123456, -0.0349, 1.26])
    assert_allclose(signal.read(x), [0.012, -0.03, 1.5], rtol=1e-12)


def test_drive_signal_noise_statistics_and_determinism() -> None:
    """Noise of 2 mA RMS on an exact current gives mean 0 and RMS 2 mA; the same seed reads
    the same (buffers preallocated or sized at the first read), and reset replays."""
    a, b = DriveSignal(noise=2e-3, seed=3, n=4), DriveSignal(noise=2e-3, seed=3)
    x = np.array([1.0, -1.0, 0.0, 3.4])
    readings = np.array([a.read(x).copy() for _ in range(5000)])
    assert np.array_equal(readings, [b.read(x).copy() for _ in range(5000)])
    error = readings - x
    assert abs(error.mean()) < 1e-4
    assert_allclose(error.std(), 2e-3, rtol=0.02)
    a.reset()
    assert np.array_equal(a.read(x), readings[0])


def test_drive_signal_from_mapping() -> None:
    """resolution and noise in the signal's unit and the seed reach the signal; absent keys
    give an exact signal."""
    data = {"resolution": entry(1e-3, "A"), "noise": entry([1e-3, 0.0], "A"), "seed": 4}
    signal = DriveSignal.from_config(drive_signal_from_mapping(data, "d", 2, "A"))
    assert_allclose(signal.resolution, [1e-3, 1e-3], rtol=0)
    assert_allclose(signal.noise, [1e-3, 0.0], rtol=0)
    assert signal.seed == 4
    exact = drive_signal_from_mapping({}, "d", 2, "rad/s")
    assert exact.resolution is None and np.all(exact.noise == 0.0)


@pytest.mark.parametrize(("data", "message"), [
    ({"resolution": entry(0.0, "A")}, "d.resolution: values must be > 0"),
    ({"resolution": entry(1e-3, "mA")}, "d.resolution.unit: expected 'A', got 'mA'"),
    ({"noise": entry(-1e-3, "A")}, "d.noise.value: values must be >= 0"),
    ({"noise": entry(float("inf"), "A")}, "d.noise.value: values must be finite"),
    ({"quantum": entry(1e-3, "A")}, "d.quantum: unknown key"),
    ({"seed": "7"}, "d.seed: expected an integer >= 0"),
])
def test_bad_drive_signal_settings_are_refused(data: dict[str, Any], message: str) -> None:
    """A zero resolution, a wrong unit, negative or infinite noise, an unknown key and a bad
    seed raise ConfigError naming the field."""
    with pytest.raises(ConfigError, match=re.escape(message)):
        drive_signal_from_mapping(data, "d", 2, "A")


def test_drive_signal_refuses_bad_values_and_counts() -> None:
    """A negative resolution, a NaN noise, or 3 noise values read as 2 signals is a
    configuration error."""
    with pytest.raises(ConfigError, match="resolution must be finite and > 0"):
        DriveSignal(resolution=-1e-3)
    with pytest.raises(ConfigError, match="noise must be finite and >= 0"):
        DriveSignal(noise=float("nan"))
    with pytest.raises(ConfigError, match="noise: 3 values for 2 signals"):
        DriveSignal(noise=np.ones(3)).read(np.zeros(2))
