"""``pkm`` refuses bad input before anything starts or is written (rate and memory limits,
output paths, unknown YAML keys) and survives a closed stdout."""

from __future__ import annotations

import json
import subprocess
import time
from pathlib import Path

import pytest
from support import PKM, one_line_error, pkm

BASE = "planar_p2p_computed_torque"


def listing(root: Path) -> list[str]:
    """Every path below ``root``, sorted."""
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("layout", ["core", "composed", "processes"])
def test_rate_above_the_maximum_is_refused_at_once(tmp_path: Path, ros_domain: int,
                                                   layout: str) -> None:
    """``--rate 1e9`` is one line naming the maximum, exit 2, in every layout, in seconds and
    with nothing written."""
    start = time.monotonic()
    out = pkm("run", BASE, "--rate", "1e9", "--layout", layout, cwd=tmp_path, timeout_s=60)
    assert "--rate: must be <= 100000 Hz" in one_line_error(out.returncode, out.stderr)
    assert time.monotonic() - start < 30.0
    assert listing(tmp_path) == []


@pytest.mark.parametrize("layout", ["core", "composed"])
def test_run_too_large_for_the_memory_is_refused_at_once(tmp_path: Path, ros_domain: int,
                                                         layout: str) -> None:
    """A run predicted to fill more than half of the available memory (2e9 steps) is refused
    with its figures before it starts, instead of growing until the machine kills it."""
    out = pkm("run", BASE, "--duration", "1e6", "--layout", layout, cwd=tmp_path, timeout_s=60)
    line = one_line_error(out.returncode, out.stderr)
    assert "the run would fill" in line and "more than half of the" in line
    assert listing(tmp_path) == []


@pytest.mark.parametrize("args", [
    ["run", BASE, "--layout", "core", "--metrics-json", "a_file/m.json"],
    ["run", BASE, "--layout", "core", "--metrics-json", "/sys/m.json"],
    ["run", BASE, "--layout", "core", "--plot", "p.xyz"],
    ["run", BASE, "--layout", "core", "--plot", "a_file/p.png"],
    ["run", BASE, "--bag", "a_file/bag"],
    ["run", BASE, "--bag", "/sys/bag"],
    ["run", BASE, "--bag", "old_bag"],
    ["compare", BASE, "--layout", "core", "--json", "a_file/c.json"],
    ["compare", BASE, "--layout", "core", "--plot", "c.xyz"],
    ["path", "p.nc", "--experiment", "veloce_gcode_npd", "--json", "/sys/p.json"],
    ["path", "p.nc", "--experiment", "veloce_gcode_npd", "--plot", "a_file/p.png"],
    ["bench", "--only", "planar2dof", "--duration", "0.01", "--json", "a_file/b.json"],
    ["bench", "--only", "planar2dof", "--rates", "2e6", "--duration", "0.01"],
    ["report", "old_bag", "--metrics-json", "/sys/m.json"],
    ["report", "old_bag", "--plot", "r.xyz"],
])
def test_bad_output_paths_are_refused_before_the_run(tmp_path: Path, ros_domain: int,
                                                     args: list[str]) -> None:
    """Outputs under a file, in /sys, with a format matplotlib cannot write, or a bag that
    exists: one line naming the option, exit 2, before the run, nothing created on disk."""
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "old_bag").mkdir()
    before = listing(tmp_path)
    start = time.monotonic()
    out = pkm(*args, cwd=tmp_path, timeout_s=120)
    line = one_line_error(out.returncode, out.stderr)
    option = next(a for a in reversed(args) if a.startswith("--") and a not in
                  ("--layout", "--experiment", "--only", "--duration"))
    assert f"pkm: error: {option}: " in line, line
    assert time.monotonic() - start < 30.0
    assert listing(tmp_path) == before


def test_output_folders_are_created_after_validation(tmp_path: Path, ros_domain: int) -> None:
    """``--metrics-json`` and ``--plot`` in folders that do not exist yet get those folders."""
    out = pkm("run", BASE, "--layout", "core", "--metrics-json", "new/m.json", "--plot",
              "figs/deep/p.svg", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "settling_time_ms" in json.loads((tmp_path / "new" / "m.json").read_text())
    assert (tmp_path / "figs" / "deep" / "p.svg").read_text().lstrip().startswith("<?xml")


def test_unknown_yaml_key_is_one_line_naming_file_and_key(tmp_path: Path, ros_domain: int,
                                                          write_experiment) -> None:
    """A misspelt experiment key is refused on one line naming the file and the closest key."""
    path = write_experiment(BASE, name="typo", duraton_s=0.1)
    out = pkm("run", str(path), "--layout", "core", cwd=tmp_path)
    assert one_line_error(out.returncode, out.stderr) == (
        "pkm: error: experiment typo.yaml: unknown key 'duraton_s' (did you mean "
        "'duration_s'?)")


def test_closed_stdout_ends_quietly_and_keeps_the_metrics(tmp_path: Path,
                                                          ros_domain: int) -> None:
    """With stdout closed by its reader (``| head``), the run still writes its metrics JSON and
    exits 141 without a BrokenPipe traceback."""
    process = subprocess.Popen([*PKM, "run", BASE, "--layout", "core", "--metrics-json",
                                "m.json"], cwd=tmp_path, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None and process.stderr is not None
    process.stdout.close()
    stderr = process.stderr.read()
    assert process.wait(timeout=120) == 141, stderr
    assert stderr == ""
    assert "settling_time_ms" in json.loads((tmp_path / "m.json").read_text())
