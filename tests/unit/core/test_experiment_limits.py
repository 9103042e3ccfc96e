"""The limits every run obeys before it starts (pkm_ros.core.experiment): the maximum rate, the
predicted memory, and timing rules whose messages a caller names its own way."""

from __future__ import annotations

import numpy as np
import pytest

from pkm_ros.core.config import InvalidValueError
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import (
    MAX_RATE_HZ,
    available_memory_bytes,
    check_delay_steps,
    check_rate_hz,
    check_run_fits,
    load_experiment,
    predicted_run_bytes,
    record_row_floats,
)
from pkm_ros.core.simulate import build_run, simulate

BASE = "planar_p2p_computed_torque"


def test_rate_above_the_maximum_is_refused_naming_the_field() -> None:
    """A rate above MAX_RATE_HZ (1e9 Hz) is refused by the override, naming ``rate_hz``."""
    assert check_rate_hz(MAX_RATE_HZ) == MAX_RATE_HZ
    with pytest.raises(InvalidValueError) as raised:
        load_experiment(BASE).with_overrides(rate_hz=1e9)
    assert raised.value.name == "rate_hz"
    assert raised.value.problem.startswith("must be <= 100000 Hz (")
    assert str(raised.value.named("--rate")).startswith("--rate: must be <= 100000 Hz")


def test_rate_above_the_maximum_in_yaml_is_refused(write_experiment) -> None:
    """An experiment file asking for 200 kHz is refused naming its field."""
    path = write_experiment(BASE, name="fast", rate_hz=2e5)
    with pytest.raises(ConfigError, match=r"^fast\.rate_hz: must be <= 100000 Hz"):
        load_experiment(path)


def test_duration_shorter_than_one_period_is_refused() -> None:
    """A run of no control period at all is refused naming ``duration_s``."""
    with pytest.raises(InvalidValueError, match="at least one control period") as raised:
        load_experiment(BASE).with_overrides(duration_s=1e-6)
    assert raised.value.name == "duration_s"


def test_delay_steps_rule() -> None:
    """command_delay_steps is an integer >= 0, the same rule for YAML and the plant node."""
    assert check_delay_steps(2) == 2
    for value, message in ((-3, "must be >= 0, got -3"), (1.5, "expected an integer, got 1.5")):
        with pytest.raises(InvalidValueError, match=message):
            check_delay_steps(value)


def test_predicted_row_is_the_row_simulate_records() -> None:
    """The row width of the memory prediction is the float64 columns of a recorded row."""
    experiment = load_experiment("h4_ellipse_impedance").with_overrides(duration_s=0.002)
    run = build_run(experiment)
    record = simulate(experiment, run)
    rows = len(record.t_s)
    columns = sum(1 if value.ndim == 1 else value.shape[1] for value in vars(record).values()
                  if isinstance(value, np.ndarray) and value.dtype == float and len(value) == rows)
    states = sum(len(slot.controller.internal_state_names()) for slot in run.slots)
    assert record_row_floats(run.robot, run.plant, states) == columns
    assert predicted_run_bytes(experiment, columns, 100) == rows * columns * 8 + 100


def test_run_larger_than_half_the_memory_is_refused() -> None:
    """A run predicted to fill more than half of the available memory is refused with its
    figures; the same run fits when the memory is large enough."""
    experiment = load_experiment(BASE)
    with pytest.raises(ConfigError, match=r"the run would fill .* GB \(401 steps x \d+ recorded "
                                          r"bytes \+ 0 trajectory bytes\), more than half"):
        check_run_fits(experiment, available=100_000)
    check_run_fits(experiment, available=10**9)
    assert (available_memory_bytes() or 0) > 0
