"""``--cpu-load N``: N busy processes beside a run, to see how real-time figures degrade
under load (what another job on the control PC does to the loop)."""

from __future__ import annotations

import contextlib
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

from pkm_ros.core.config import checked_number

# More busy processes than this says more about the scheduler than about the loop.
MAX_CPU_LOAD = 64
_BUSY = "while True:\n    pass\n"


def check_cpu_load(value: Any) -> int:
    """A number of busy processes: an integer in [0, MAX_CPU_LOAD].

    Raises:
        InvalidValueError: Not an integer, or out of range (the caller names it).
    """
    return int(checked_number(value, integer=True, minimum=0, maximum=MAX_CPU_LOAD))


@contextlib.contextmanager
def cpu_load(n: int) -> Iterator[list[subprocess.Popen[bytes]]]:
    """Run ``n`` processes that each spin one CPU for as long as the block lasts; they are
    killed (and reaped) when it ends, however it ends."""
    busy = [subprocess.Popen([sys.executable, "-c", _BUSY], stdin=subprocess.DEVNULL,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for _ in range(check_cpu_load(n))]
    try:
        yield busy
    finally:
        for process in busy:
            process.kill()
        for process in busy:
            process.wait()
