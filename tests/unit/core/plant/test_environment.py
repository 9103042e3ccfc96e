"""External wrench sources (constant, periodic, table) and the environment YAML parser."""

from __future__ import annotations

import copy
import math
import re
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.environment import (
    ConstantWrench,
    PeriodicWrench,
    TableWrench,
    environment_from_mapping,
)

SRC = "ARROW cutting-force estimate"
PERIODIC: dict[str, Any] = {
    "frame": "tool", "axes": "local", "type": "periodic",
    "offset": {"value": [0, 0, -50, 0, 0, 0], "unit": "N, N*m", "source": SRC},
    "amplitude": {"value": [5, 0, 10, 0, 0, -0.5], "unit": "N, N*m", "source": SRC},
    "frequency": {"value": 400.0, "unit": "Hz", "source": SRC},
    "phase": {"value": [0, 0, 0.5, 0, 0, 1.0], "unit": "rad", "source": SRC},
}
TABLE: dict[str, Any] = {
    "frame": "tool", "type": "table",
    "rows": {"value": [[0.1, 0, 0, 0, 0, 0, 0], [0.2, 10, 0, -80, 0, 0, 2],
                       [0.4, 10, 0, -40, 0, 0, 0]], "unit": "s, N, N*m", "source": SRC},
}
CONSTANT: dict[str, Any] = {
    "frame": "plate", "axes": "world", "type": "constant",
    "wrench": {"value": [1, 2, 3, 0.1, 0.2, 0.3], "unit": "N, N*m", "source": SRC},
}


def test_constant_wrench_is_constant_and_caller_edits_do_not_stick() -> None:
    """w(t) = w0 at any t, even after the caller wrote into a returned view."""
    source = ConstantWrench(np.array([1.0, 2, 3, 4, 5, 6]))
    source.wrench(0.0)[:] = 0.0
    assert_allclose(source.wrench(12.5), [1, 2, 3, 4, 5, 6], rtol=0)


def test_periodic_wrench_matches_its_closed_form() -> None:
    """w_i(t) = offset_i + amplitude_i sin(2 pi f_i t + phase_i) at several times."""
    offset = np.array([0.0, 1, -50, 0, 0, 0.2])
    amplitude = np.array([5.0, 0, 10, 1, 0, -0.5])
    frequency = np.array([400.0, 400, 400, 50, 0, 1])
    phase = np.array([0.0, 0, 0.5, -1, 2, 1])
    source = PeriodicWrench(offset, amplitude, frequency, phase)
    for t in (0.0, 1.3e-4, 2.5e-3, 0.7):
        expected = [o + a * math.sin(2 * math.pi * f * t + p)
                    for o, a, f, p in zip(offset, amplitude, frequency, phase)]
        assert_allclose(source.wrench(t), expected, rtol=1e-12, atol=1e-12)


def test_table_interpolates_linearly_and_holds_its_ends() -> None:
    """Between rows w is the linear interpolation; before and after, the end rows."""
    times = np.array([0.1, 0.2, 0.4])
    rows = np.array([[0.0, 0, 0, 0, 0, 0], [10, 0, -80, 0, 0, 2], [10, 0, -40, 0, 0, 0]])
    source = TableWrench(times, rows)
    assert_allclose(source.wrench(-1.0), rows[0], rtol=0)
    assert_allclose(source.wrench(0.1), rows[0], rtol=0)
    assert_allclose(source.wrench(0.125), [2.5, 0, -20, 0, 0, 0.5], rtol=1e-12)
    assert_allclose(source.wrench(0.2), rows[1], rtol=1e-12)
    assert_allclose(source.wrench(0.35), [10, 0, -50, 0, 0, 0.5], rtol=1e-12)
    assert_allclose(source.wrench(0.4), rows[2], rtol=0)
    assert_allclose(source.wrench(9.0), rows[2], rtol=0)
    dense = np.linspace(0.0, 0.5, 101)
    expected = np.column_stack([np.interp(dense, times, rows[:, i]) for i in range(6)])
    assert_allclose([source.wrench(t).copy() for t in dense], expected, rtol=1e-12, atol=1e-12)


def test_sources_return_a_reused_buffer() -> None:
    """wrench() returns the same preallocated array every call."""
    source = TableWrench(np.array([0.0, 1.0]), np.zeros((2, 6)))
    assert source.wrench(0.5) is source.wrench(0.7)


def test_parser_builds_each_source_with_frame_and_axes() -> None:
    """The three source types parse; axes defaults to world; the sources give their closed
    forms."""
    env = environment_from_mapping({"wrenches": [PERIODIC, TABLE, CONSTANT], "contacts": []},
                                   "robot.environment")
    assert [(w.frame, w.axes) for w in env.wrenches] == [
        ("tool", "local"), ("tool", "world"), ("plate", "world")]
    assert env.contacts == ()
    t = 1e-4
    fz = -50 + 10 * math.sin(2 * math.pi * 400 * t + 0.5)
    mz = -0.5 * math.sin(2 * math.pi * 400 * t + 1.0)
    assert_allclose(env.wrenches[0].source.wrench(t),
                    [5 * math.sin(2 * math.pi * 400 * t), 0, fz, 0, 0, mz], rtol=1e-12)
    assert_allclose(env.wrenches[1].source.wrench(0.3), [10, 0, -60, 0, 0, 1], rtol=1e-12)
    assert_allclose(env.wrenches[2].source.wrench(0.0), [1, 2, 3, 0.1, 0.2, 0.3], rtol=0)


def test_empty_environment_has_no_wrench() -> None:
    """An empty mapping (or empty lists) gives no wrench and no contact."""
    assert environment_from_mapping({}, "e").wrenches == ()
    assert environment_from_mapping({"wrenches": None}, "e").wrenches == ()


def bad(base: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    """A copy of ``base`` with ``base[path[0]][path[1]]...`` set to ``value`` (deleted when
    value is ...)."""
    data = copy.deepcopy(base)
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is ...:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize(("entry", "message"), [
    (bad(PERIODIC, ("offset", "value"), [0, 0, -50]),
     "offset.value: expected 6 values (fx, fy, fz, mx, my, mz), got [0, 0, -50]"),
    (bad(PERIODIC, ("amplitude", "value"), 3.0), "amplitude.value: expected 6 values"),
    (bad(PERIODIC, ("frequency", "value"), -400.0), "frequency.value: values must be >= 0"),
    (bad(PERIODIC, ("phase", "value"), float("nan")), "phase.value: values must be finite"),
    (bad(PERIODIC, ("offset", "unit"), "N"), "offset.unit: expected 'N, N*m', got 'N'"),
    (bad(PERIODIC, ("phase", "source"), ""), "phase.source"),
    (bad(PERIODIC, ("phase",), ...), "phase: missing"),
    (bad(PERIODIC, ("type",), "chirp"),
     "type: expected one of constant, periodic, table, got 'chirp'"),
    (bad(PERIODIC, ("axes",), "body"), "axes: expected world or local, got 'body'"),
    (bad(PERIODIC, ("frame",), ""), "frame: expected a frame name"),
    (bad(PERIODIC, ("wrench",), CONSTANT["wrench"]), "wrench: unknown key for a periodic"),
    (bad(TABLE, ("rows", "value"), [[0.1, 0, 0, 0, 0, 0, 0], [0.1, 1, 0, 0, 0, 0, 0]]),
     "rows: times must be strictly increasing, row 1 has t = 0.1 s after 0.1 s"),
    (bad(TABLE, ("rows", "value"), [[0.2, 0, 0, 0, 0, 0, 0], [0.1, 1, 0, 0, 0, 0, 0]]),
     "rows: times must be strictly increasing"),
    (bad(TABLE, ("rows", "value"), [[0.1, 0, 0, 0, 0, 0], [0.2, 1, 0, 0, 0, 0]]),
     "rows.value: expected rows of 7 numbers [t, fx, fy, fz, mx, my, mz], got shape (2, 6)"),
    (bad(TABLE, ("rows", "value"), [[0.1, 0, 0, 0, 0, 0, 0]]),
     "rows: expected at least 2 rows"),
    (bad(TABLE, ("rows", "value"), [[0.1, 0, 0, 0, 0, 0, 0], [0.2, 1, 0, 0, 0, 0]]),
     "rows.value: expected rows of 7 numbers"),
    (bad(TABLE, ("rows", "value"), [[0.1, 0, 0, 0, 0, 0, 0], [float("inf"), 0, 0, 0, 0, 0, 0]]),
     "rows: values must be finite"),
    (bad(TABLE, ("rows", "unit"), "N, N*m"), "rows.unit: expected 's, N, N*m'"),
    (bad(CONSTANT, ("wrench", "value"), [1, 2, 3, 4, 5, 6, 7]), "wrench.value: expected 6"),
])
def test_bad_wrenches_are_refused(entry: dict[str, Any], message: str) -> None:
    """Wrong lengths, negative frequencies, NaN, wrong units, missing source or entry, unknown
    type, axes or key, empty frame, and non-increasing, short or ragged tables raise
    ConfigError naming the entry and the field."""
    with pytest.raises(ConfigError, match=re.escape(f"e.wrenches[0].{message}")):
        environment_from_mapping({"wrenches": [entry]}, "e")


def test_environment_level_errors() -> None:
    """A contact of an unknown type, an unknown key and a non-list are refused."""
    with pytest.raises(ConfigError, match=re.escape(
            "e.contacts[0].type: expected sphere, got 'cube'")):
        environment_from_mapping({"contacts": [{"type": "cube"}]}, "e")
    with pytest.raises(ConfigError, match=re.escape("e.wrench: unknown key")):
        environment_from_mapping({"wrench": []}, "e")
    with pytest.raises(ConfigError, match=re.escape("e.wrenches: expected a list")):
        environment_from_mapping({"wrenches": PERIODIC}, "e")
