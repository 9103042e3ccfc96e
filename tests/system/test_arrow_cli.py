"""ARROW from the command line: Table 3 beside the paper, the regularisation comparison and a
user's own G-code program (seed 002)."""

from __future__ import annotations

import json
from pathlib import Path

from support import one_line_error, pkm

SHORT = "G21 G90\nG1 X5 A5 F600\nG1 X10 A5 C-1\n"  # 1.4 s of motion


def test_compare_shows_what_the_regularisation_is_for(tmp_path: Path) -> None:
    """Over the first 0.5 s of the finishing pass the unregularised integral builds a
    null-space force of kN that PIDFF keeps at round-off; Table 3 is withheld (a shortened
    run is not the paper's program)."""
    out = pkm("compare", "arrow_pyramid_pid_noreg_pass", "arrow_pyramid_pidff_pass", "--layout",
              "core", "--duration", "0.5", "--json", "c.json", cwd=tmp_path, timeout_s=600.0)
    assert out.returncode == 0, out.stderr
    assert "seed 002 Table 3" not in out.stdout
    assert "(paper figures not shown: arrow_pyramid_pid_noreg_pass, arrow_pyramid_pidff_pass " \
        "shortened by --duration)" in out.stdout
    results = json.loads((tmp_path / "c.json").read_text())
    noreg, pidff = results["arrow_pyramid_pid_noreg_pass"], results["arrow_pyramid_pidff_pass"]
    assert noreg["peak_module_integral_null"] > 1000.0
    assert pidff["peak_module_integral_null"] < 1e-6
    assert noreg["peak_antagonistic_force_n"] > 100.0 * pidff["peak_antagonistic_force_n"]


def test_run_gcode_runs_the_users_program_and_writes_the_figure(tmp_path: Path) -> None:
    """``pkm run arrow_gcode --gcode MY.nc`` follows that program to its end, with tracking at
    the 0.1 mm level of the finishing pass and a Fig. 28-29 style PNG."""
    (tmp_path / "my.nc").write_text(SHORT, encoding="utf-8")
    out = pkm("run", "arrow_gcode", "--gcode", "my.nc", "--layout", "core", "--metrics-json",
              "m.json", "--plot", "p.png", cwd=tmp_path, timeout_s=600.0)
    assert out.returncode == 0, out.stderr
    assert "--gcode my.nc: the motion ends at t = " in out.stdout
    duration_s = float(out.stdout.split("duration_s = ")[1].split(" s")[0])
    steps = int(out.stdout.split("core layout, ")[1].split(" steps")[0])
    assert abs(steps - duration_s * 5000) <= 1
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert 0.0 < metrics["rmset_c_m"] < 5e-4
    assert metrics["saturated_step_share_module"] == 0.0
    assert (tmp_path / "p.png").stat().st_size > 50_000


def test_core_layout_refuses_a_bag_before_anything_is_written(tmp_path: Path) -> None:
    """Asking the core layout for a bag is a one-line error, not a run that silently records
    nothing."""
    out = pkm("run", "arrow_pyramid_pidff_pass", "--layout", "core", "--bag", "b", cwd=tmp_path)
    assert "--bag: the core layout records no bag" in one_line_error(out.returncode, out.stderr)
    assert not (tmp_path / "b").exists()
