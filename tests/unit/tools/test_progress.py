"""The progress line: shown on a terminal, silent when piped."""

from __future__ import annotations

import io

from pkm_ros.tools.progress import Progress


class Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_sim_time_real_time_factor_and_eta() -> None:
    """On a terminal, one line names the sim time reached of the total, the real-time
    factor and the ETA, and close ends it with a newline."""
    stream = Terminal()
    progress = Progress("demo", n_steps=1000, period_s=1e-3, stream=stream, every_s=0.0)
    progress(500)
    progress.close()
    text = stream.getvalue()
    assert text.startswith("\rdemo: t = 0.50 / 1.00 s sim, real-time factor ")
    assert "ETA" in text and text.endswith("\n")


def test_a_pipe_gets_nothing() -> None:
    """Piped (not a terminal), nothing is written."""
    stream = io.StringIO()
    progress = Progress("demo", n_steps=1000, period_s=1e-3, stream=stream, every_s=0.0)
    progress(500)
    progress.close()
    assert stream.getvalue() == ""
