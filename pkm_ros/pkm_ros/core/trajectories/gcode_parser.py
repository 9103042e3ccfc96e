"""G-code reader for the seed 002 section 4 trajectory: a documented subset, modal state ours.

Supported (RS-274 style, case-insensitive, spaces anywhere between words):
    G0 / G00   rapid move (runs at the experiment's ``rapid_feed_m_s``, not at F)
    G1 / G01   feed move at the modal F
    G20 / G21  inch / millimetre units for X Y Z and F (default G21)
    G90 / G91  absolute / incremental coordinates (default G90)
    X Y Z      tool position [mm or in], machine coordinates relative to the program zero
    A C        rotations [deg] about the machine's x and z axes (never scaled by G20/G21)
    F          feed [mm/min or in/min], modal, > 0; speed along the path's length (see gcode.py)
    N          line number, only as the first word of a line (ignored)
    ( ... ) and ; ...   comments;  blank lines;  a line holding only ``%`` (tape delimiter)
G0/G1 are modal: a line with coordinates but no G word repeats the last motion. Anything
else (another G or M code, an unknown letter, a letter without a number, a word twice on a
line, G0 and G1 together, a coordinate before any G0/G1, F <= 0) is a ConfigError
``FILE:LINE:COLUMN: FIELD: reason``.

Why our own tokenizer: the maintained PyPI parser ``gcodeparser`` (0.3.0) extracts words with
a regular expression and skips text it does not match, so it cannot refuse malformed input
or report a column; ``pygcode`` (0.2.1) has had no release since 2017. The subset above needs
about a hundred lines.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from pkm_ros.core.errors import ConfigError

AXES = ("X", "Y", "Z", "A", "C")  # order of GcodeMove.target
LINEAR_AXES = ("X", "Y", "Z")
MM_M = 1e-3  # [m/mm]
INCH_M = 0.0254  # [m/in]
_NUMBER_CHARS = "0123456789.+-"


@dataclass(frozen=True)
class GcodeMove:
    """One programmed G0/G1 end point.

    Attributes:
        line: 1-based line of the file that programmed it.
        rapid: True for G0, False for G1.
        target: (X, Y, Z, A, C) after the move, absolute, in [m, m, m, rad, rad].
        feed_m_s: The modal F of a G1 move [m/s]; None for G0.
    """

    line: int
    rapid: bool
    target: tuple[float, float, float, float, float]
    feed_m_s: float | None


@dataclass(frozen=True)
class GcodeProgram:
    """A parsed program: its moves from the program zero (all axes 0, where the robot starts).

    Attributes:
        name: File name used in messages.
        moves: The G0/G1 end points in program order.
        axes_used: Axis letters the program moves, each with the (line, column) of its first
            word, for errors about the axis mapping.
    """

    name: str
    moves: tuple[GcodeMove, ...]
    axes_used: dict[str, tuple[int, int]]


def read_program(path: str, field: str) -> str:
    """The text of the G-code file at ``path``.

    Raises:
        ConfigError: The file is missing or unreadable (naming ``field``), or not UTF-8
            (naming its line and column).
    """
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise ConfigError(f"{field}: cannot read G-code file {path}: {error.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - (data.rfind(b"\n", 0, error.start) + 1) + 1
        raise ConfigError(f"{path}:{line}:{column}: file: not UTF-8 (byte "
                          f"0x{data[error.start]:02x})") from None


def parse_program(text: str, name: str) -> GcodeProgram:
    """Parse G-code ``text`` (``name`` for messages) into its moves, in SI units.

    Raises:
        ConfigError: ``name:line:column: field: reason`` for anything outside the subset, or
            ``name:1: program: ...`` when it holds no move.
    """
    state = _Modal()
    moves: list[GcodeMove] = []
    axes_used: dict[str, tuple[int, int]] = {}
    for number, raw in enumerate(text.split("\n"), start=1):
        move = state.line(_words(raw.rstrip("\r"), name, number), name, number, axes_used)
        if move is not None:
            moves.append(move)
    if not moves:
        raise ConfigError(f"{name}:1: program: no G0/G1 move (empty program)")
    return GcodeProgram(name, tuple(moves), axes_used)


@dataclass(frozen=True)
class _Word:
    letter: str
    value: float
    text: str  # the number as written
    column: int  # 1-based column of the letter


def _words(raw: str, name: str, number: int) -> list[_Word]:
    """The words of one line, comments removed; refuses anything that is not LETTER NUMBER."""
    if raw.strip() == "%":
        return []
    words: list[_Word] = []
    i, n = 0, len(raw)
    while i < n:
        char = raw[i]
        if char.isspace():
            i += 1
        elif char == ";":
            break
        elif char == "(":
            end = raw.find(")", i)
            if end < 0:
                raise ConfigError(f"{name}:{number}:{i + 1}: comment: '(' without ')'")
            i = end + 1
        elif char.isascii() and char.isalpha():
            column = i + 1
            i += 1
            while i < n and raw[i] in " \t":
                i += 1
            start = i
            while i < n and raw[i] in _NUMBER_CHARS:
                i += 1
            text = raw[start:i]
            letter = char.upper()
            try:
                value = float(text)
            except ValueError:
                raise ConfigError(f"{name}:{number}:{column}: {letter}: expected a number after "
                                  f"{char!r}, got {text or raw[start:start + 8]!r}") from None
            if not math.isfinite(value):
                raise ConfigError(f"{name}:{number}:{column}: {letter}: malformed number "
                                  f"{text!r}")
            words.append(_Word(letter, value, text, column))
        else:
            raise ConfigError(f"{name}:{number}:{i + 1}: {char!r}: unexpected character "
                              "(expected a word such as G1, X10.5, or a comment)")
    return words


class _Modal:
    """The modal state: units, distance mode, motion, feed and the current position."""

    def __init__(self) -> None:
        self.unit_m = MM_M  # [m per program unit] G21
        self.incremental = False  # G91
        self.motion: str | None = None  # "G0" / "G1"
        self.feed_m_s: float | None = None  # [m/s]
        self.position = [0.0] * len(AXES)  # [m, m, m, rad, rad]

    def line(self, words: list[_Word], name: str, number: int,
             axes_used: dict[str, tuple[int, int]]) -> GcodeMove | None:
        """Apply one line's words; the move it programs, if any."""
        seen: dict[str, _Word] = {}
        motion: _Word | None = None
        coordinates: dict[str, _Word] = {}
        feed: _Word | None = None
        for index, word in enumerate(words):
            at = f"{name}:{number}:{word.column}"
            if word.letter == "N":
                if index != 0 or not word.text.isdigit():
                    raise ConfigError(f"{at}: N: a line number must be the first word and an "
                                      f"integer, got N{word.text}")
                continue
            if word.letter == "G":
                code = _g_code(word, at)
                if code in ("G0", "G1"):
                    if motion is not None:
                        raise ConfigError(f"{at}: G: G0 and G1 on one line")
                    motion = word
                    self.motion = code
                elif code in ("G20", "G21"):
                    self.unit_m = INCH_M if code == "G20" else MM_M
                else:
                    self.incremental = code == "G91"
                continue
            if word.letter in seen:
                raise ConfigError(f"{at}: {word.letter}: given twice on one line")
            seen[word.letter] = word
            if word.letter in AXES:
                coordinates[word.letter] = word
                axes_used.setdefault(word.letter, (number, word.column))
            elif word.letter == "F":
                if not word.value > 0.0:
                    raise ConfigError(f"{at}: F: feed must be > 0, got {word.text}")
                feed = word
            else:
                raise ConfigError(f"{at}: {word.letter}: unknown word {word.letter}{word.text} "
                                  "(supported: G0 G1 G20 G21 G90 G91 X Y Z A C F N)")
        if feed is not None:
            self.feed_m_s = feed.value * self.unit_m / 60.0
        if not coordinates:
            return None
        first = min(coordinates.values(), key=lambda w: w.column)
        at = f"{name}:{number}:{first.column}"
        if self.motion is None:
            raise ConfigError(f"{at}: {first.letter}: coordinate before any G0/G1 (no motion "
                              "mode)")
        if self.motion == "G1" and self.feed_m_s is None:
            raise ConfigError(f"{at}: F: G1 move without a feed (no F word so far)")
        for letter, word in coordinates.items():
            i = AXES.index(letter)
            value = word.value * (self.unit_m if letter in LINEAR_AXES else math.pi / 180.0)
            self.position[i] = self.position[i] + value if self.incremental else value
        rapid = self.motion == "G0"
        return GcodeMove(number, rapid, tuple(self.position),  # type: ignore[arg-type]
                         None if rapid else self.feed_m_s)


def _g_code(word: _Word, at: str) -> str:
    """``G0`` .. ``G91`` for the supported G words (G00 = G0); else a ConfigError."""
    if word.text.isdigit():
        code = f"G{int(word.text)}"
        if code in ("G0", "G1", "G20", "G21", "G90", "G91"):
            return code
    raise ConfigError(f"{at}: G: unsupported G{word.text} (supported: G0 G1 G20 G21 G90 G91)")
