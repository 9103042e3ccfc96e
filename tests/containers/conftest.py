"""The container tests run only under `make containers-test` (PKM_CONTAINERS_TEST=1): they need
docker, Compose and the pkm image, so `make test` (plain pytest) never collects them."""

from __future__ import annotations

import os

import pytest

collect_ignore_glob = [] if os.environ.get("PKM_CONTAINERS_TEST") == "1" else ["test_*.py"]
_TIMINGS: list[str] = []


@pytest.fixture
def phase_times():
    """Call with (what, {phase: seconds}); printed at the end of the session."""

    def record(what: str, timings: dict[str, float]) -> None:
        _TIMINGS.append(f"{what}: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()))

    return record


def pytest_terminal_summary(terminalreporter) -> None:
    if _TIMINGS:
        terminalreporter.section("container phases (wall time)")
        for line in _TIMINGS:
            terminalreporter.write_line(line)
