"""The CLI's real-time and fault options are checked like every other input: one clear
line and exit status 2 before anything is created on disk."""

from __future__ import annotations

from pathlib import Path

import pytest
from support import one_line_error, pkm

BASE = "planar_p2p_computed_torque"


@pytest.mark.parametrize("arguments, message", [
    (["--timing", "fast"], "--timing: expected one of lockstep, realtime, got 'fast'"),
    (["--timing", "realtime", "--layout", "core"],
     "--timing realtime: the core layout has no wall clock to keep"),
    (["--fault", "kill:controller@0.05"], "kill is a real-time fault"),
    (["--fault", "kill:recorder@0.05", "--timing", "realtime"], "no node named 'recorder'"),
    (["--fault", "drop:comand:p=0.1"], "topic: expected one of command, state"),
    (["--fault", "delay:state:steps=3@0.3"], "is not before the end of the run"),
    (["--cpu-load", "-1"], "--cpu-load"),
])
def test_bad_timing_and_fault_options_exit_2_before_anything_is_written(
        tmp_path: Path, ros_domain: int, arguments: list[str], message: str) -> None:
    """Each bad option ends with exit status 2 and one error line naming it; nothing is
    created in the working directory (no runs/ folder, no bag)."""
    out = pkm("run", BASE, "--duration", "0.1", *arguments, cwd=tmp_path, timeout_s=120)
    assert message in one_line_error(out.returncode, out.stderr)
    assert list(tmp_path.iterdir()) == []


def test_bench_refuses_cpu_load_without_real_time(tmp_path: Path) -> None:
    """--cpu-load on a lockstep bench is refused: it measures real-time figures."""
    out = pkm("bench", "--cpu-load", "1", "--only", "planar2dof", cwd=tmp_path, timeout_s=120)
    assert "--cpu-load: measures real-time figures" in one_line_error(out.returncode,
                                                                      out.stderr)


def test_a_lockstep_run_with_faults_says_what_acted(tmp_path: Path) -> None:
    """A core-layout run with a command drop prints the fault and how many steps it acted on
    (about half of the 180 steps in its window)."""
    out = pkm("run", BASE, "--duration", "0.1", "--layout", "core", "--fault",
              "drop:command:p=0.5@0.01", cwd=tmp_path, timeout_s=120)
    assert out.returncode == 0, out.stderr
    assert "fault: drop command (p = 0.5) of every controller from 0.01 s to the end (seed 0)" \
        in out.stdout
    acted = int(out.stdout.split("faults acted on ")[1].split()[0])
    assert 60 < acted < 120
