"""The G-code subset of seed 002 section 4: modal state, units, and one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.trajectories.gcode_parser import parse_program, read_program


def targets(text: str) -> list[tuple[float, ...]]:
    """The absolute (X, Y, Z, A, C) end points of a program [m, rad]."""
    return [m.target for m in parse_program(text, "t.nc").moves]


def test_words_units_and_modal_motion() -> None:
    """Millimetres by default, G20 inches, A and C in degrees; G1 and F stay modal."""
    program = parse_program("G1 X10 Y-2.5 F600\nZ1.5 A90\nG20 X1 C-45 F10\n", "t.nc")
    first, second, third = program.moves
    assert_allclose(first.target, (0.010, -0.0025, 0.0, 0.0, 0.0), rtol=0, atol=1e-18)
    assert_allclose(second.target, (0.010, -0.0025, 0.0015, math.pi / 2, 0.0), rtol=0,
                    atol=1e-16)
    assert_allclose(third.target, (0.0254, -0.0025, 0.0015, math.pi / 2, -math.pi / 4),
                    rtol=0, atol=1e-16)
    assert first.feed_m_s == pytest.approx(0.01, rel=1e-15)  # 600 mm/min
    assert second.feed_m_s == first.feed_m_s and not second.rapid
    assert third.feed_m_s == pytest.approx(10 * 0.0254 / 60, rel=1e-15)  # 10 in/min
    assert [m.line for m in program.moves] == [1, 2, 3]
    assert program.axes_used == {"X": (1, 4), "Y": (1, 8), "Z": (2, 1), "A": (2, 6),
                                 "C": (3, 8)}


def test_incremental_rapid_comments_line_numbers_and_blank_lines() -> None:
    """G91 adds to the position (G90 goes back); G0 has no feed; comments, N words, %, blank
    lines and lower case are accepted."""
    text = ("%\n(a program)\n\nN10 g91 g0 x5 (rapid) y5 ; to (5, 5)\nN20 G1 X5 F1200\n"
            "N30 G90 Y0\n%\n")
    program = parse_program(text, "t.nc")
    assert [m.line for m in program.moves] == [4, 5, 6]
    assert [m.rapid for m in program.moves] == [True, False, False]
    assert program.moves[0].feed_m_s is None
    assert_allclose([m.target[:2] for m in program.moves],
                    [(0.005, 0.005), (0.010, 0.005), (0.010, 0.0)], rtol=0, atol=1e-18)


def test_a_feed_word_alone_changes_the_feed_of_the_next_moves() -> None:
    """``F`` on a line without coordinates programs no move but sets the modal feed."""
    program = parse_program("G1 X1 F60\nF120\nX2\n", "t.nc")
    assert [m.feed_m_s for m in program.moves] == pytest.approx([0.001, 0.002], rel=1e-15)


@pytest.mark.parametrize(("text", "where"), [
    ("G1 X1 F100\nM3 S1000\n", "t.nc:2:1: M: unknown word M3"),
    ("G1 X F100\n", "t.nc:1:4: X: expected a number after 'X'"),
    ("G1 X1 Y2..5 F100\n", "t.nc:1:7: Y: expected a number after 'Y', got '2..5'"),
    ("G1 X1 F0\n", "t.nc:1:7: F: feed must be > 0, got 0"),
    ("G1 X1 F-5\n", "t.nc:1:7: F: feed must be > 0, got -5"),
    ("G1 X1\n", "t.nc:1:4: F: G1 move without a feed"),
    ("X1 F100\n", "t.nc:1:1: X: coordinate before any G0/G1"),
    ("G1 X1 X2 F100\n", "t.nc:1:7: X: given twice on one line"),
    ("G0 G1 X1 F100\n", "t.nc:1:4: G: G0 and G1 on one line"),
    ("G2 X1 Y1 I1 F100\n", "t.nc:1:1: G: unsupported G2"),
    ("G1 X1 F100 (feed\n", "t.nc:1:12: comment: '(' without ')'"),
    ("G1 X1 N10 F100\n", "t.nc:1:7: N: a line number must be the first word"),
    ("G1 X1 F100\nG1 X2 # five\n", "t.nc:2:7: '#': unexpected character"),
    ("G1 B1 F100\n", "t.nc:1:4: B: unknown word B1"),
])
def test_anything_outside_the_subset_names_file_line_column_and_field(text: str,
                                                                      where: str) -> None:
    """Each malformed or unsupported input is a ConfigError FILE:LINE:COLUMN: FIELD: ..."""
    with pytest.raises(ConfigError) as error:
        parse_program(text, "t.nc")
    assert str(error.value).startswith(where), str(error.value)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("text", ["", "\n\n", "(only a comment)\n%\n%\n", "G21 G90 F100\n"])
def test_a_program_without_moves_is_refused(text: str) -> None:
    """An empty program, or one that only sets modes, has no path to follow."""
    with pytest.raises(ConfigError, match=r"^t\.nc:1: program: no G0/G1 move"):
        parse_program(text, "t.nc")


def test_read_program_refuses_non_utf8_naming_line_and_column(tmp_path: Path) -> None:
    """A Latin-1 byte is reported at its line and column; a missing file names the field."""
    path = tmp_path / "latin1.nc"
    path.write_bytes(b"G1 X1 F100\nG1 X2 (caf\xe9)\n")
    with pytest.raises(ConfigError, match=r"latin1\.nc:2:11: file: not UTF-8 \(byte 0xe9\)"):
        read_program(str(path), "trajectory.file")
    with pytest.raises(ConfigError, match=r"^trajectory\.file: cannot read G-code file"):
        read_program(str(tmp_path / "missing.nc"), "trajectory.file")
    path.write_text("G1 X1 F100\n", encoding="utf-8")
    assert read_program(str(path), "trajectory.file") == "G1 X1 F100\n"
