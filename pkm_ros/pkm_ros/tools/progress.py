"""One status line for a long run on a terminal: sim time, real-time factor, ETA.

Silent when the stream is not a terminal (piped, redirected, CI), so scripts and logs get
only the results.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Call with the control step reached; prints at most once per ``every_s`` of wall time.

    Attributes:
        enabled: The stream is a terminal.
    """

    def __init__(self, name: str, n_steps: int, period_s: float, stream: TextIO | None = None,
                 every_s: float = 1.0) -> None:
        self.name, self.n_steps, self.period_s = name, n_steps, period_s
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty()
        self.every_s = every_s
        self._start = time.perf_counter()
        self._last = self._start
        self._shown = False

    def __call__(self, k: int) -> None:
        """Show the progress at step ``k`` if a second has passed since the last line."""
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self._last < self.every_s or k <= 0:
            return
        self._last = now
        wall = now - self._start
        rtf = k * self.period_s / wall
        eta = (self.n_steps - k) * self.period_s / rtf if rtf > 0 else float("inf")
        self.stream.write(f"\r{self.name}: t = {k * self.period_s:.2f} / "
                          f"{self.n_steps * self.period_s:.2f} s sim, real-time factor "
                          f"{rtf:.2f}, ETA {eta:.0f} s   ")
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        """End the status line (if one was shown)."""
        if self._shown:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = False
