"""``pkm path`` and ``pkm run --gcode``: a G-code program on VELOCE, and one-line errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml
from support import one_line_error, pkm

REPO = Path(__file__).resolve().parents[2]
CONTOUR = REPO / "config" / "gcode" / "veloce_pocket_contour.nc"
SHORT = "G21 G90\nG1 X10 Y0 F3000\nX10 Y10 C5\nX0 Y0 C0\n"  # 0.7 s of motion


def test_path_prints_the_summary_and_writes_json_and_plot(tmp_path: Path) -> None:
    """``pkm path`` resamples the shipped contour without running a robot: jerk and
    acceleration within the experiment's limits, constant-feed spacing V Ts, a figure."""
    out = pkm("path", str(CONTOUR), "--experiment", "veloce_gcode_npd", "--json", "p.json",
              "--plot", "out/p.png", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "p.json").read_text())
    moves = [n for n, line in enumerate(CONTOUR.read_text().splitlines(), start=1)
             if re.search(r"[XYZC]-?[0-9]", line.split("(")[0])]
    assert summary["points"] == len(summary["point_poses"]) == len(moves) + 1
    assert summary["point_lines"] == [0, *moves]
    assert summary["point_poses"][0] == [0.0, 0.0, -0.70, 0.0]
    assert summary["max_path_jerk_m_s3"] <= summary["jerk_max_m_s3"]
    assert summary["max_path_acceleration_m_s2"] <= summary["acceleration_max_m_s2"] * 1.000001
    assert summary["cruise_spacing_error_m"] <= 1e-5 * min(summary["feeds_m_s"]) * 1e-4
    assert summary["max_path_speed_m_s"] == pytest.approx(max(summary["feeds_m_s"]), rel=1e-12)
    assert summary["actuator_speed_limit"]["source"] == "veloce.plant.ratings.speed, rad/s"
    assert f"length {summary['length_m'] * 1e3:.6g} mm" in out.stdout
    assert (tmp_path / "out" / "p.png").stat().st_size > 20_000


def test_run_gcode_follows_another_program_on_the_core_layout(tmp_path: Path) -> None:
    """``pkm run EXPERIMENT --gcode FILE`` runs that program: the duration follows it and the
    tracking error stays at the NPD level of the p2p experiments (RMSET < 0.01 cm)."""
    (tmp_path / "short.nc").write_text(SHORT, encoding="utf-8")
    out = pkm("run", "veloce_gcode_npd", "--gcode", "short.nc", "--layout", "core",
              "--metrics-json", "m.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "--gcode short.nc: the motion ends at t = " in out.stdout
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert 0.0 < metrics["rmse_t_cm"] < 0.01
    end = float(out.stdout.split("the motion ends at t = ")[1].split(" s")[0])
    assert abs(metrics["n_samples"] - (end * 1e4 + 1)) <= 1  # the samples of t = 0 .. end


@pytest.mark.parametrize(("program", "field"), [
    (b"G1 X1 F100\nG1 X2 M3\n", ":2:7: M: unknown word M3"),
    (b"G1 X F100\n", ":1:4: X: expected a number"),
    (b"G1 X1 F0\n", ":1:7: F: feed must be > 0"),
    (b"(nothing)\n", ":1: program: no G0/G1 move"),
    (b"G1 X1 F100\n(\xff)\n", ":2:2: file: not UTF-8"),
    (b"G1 X800 F100\n", ":1: move: pose [0.8, 0, -0.7, 0] is out of reach"),
])
def test_bad_programs_are_one_line_errors_before_any_node(tmp_path: Path, program: bytes,
                                                         field: str) -> None:
    """``pkm path`` and ``pkm run --gcode`` refuse a bad program with one line naming the
    file, line and field, exit code 2, and no bag."""
    (tmp_path / "bad.nc").write_bytes(program)
    for args in (("path", "bad.nc", "--experiment", "veloce_gcode_npd"),
                 ("run", "veloce_gcode_npd", "--gcode", "bad.nc", "--bag", "bag")):
        out = pkm(*args, cwd=tmp_path)
        line = one_line_error(out.returncode, out.stderr)
        assert f"{tmp_path / 'bad.nc'}{field}" in line, line
    assert not (tmp_path / "bag").exists()


def test_bad_options_and_limits_are_one_line_errors(tmp_path: Path) -> None:
    """A non-gcode experiment with --gcode, a --plot matplotlib cannot write, and jerk or
    acceleration <= 0 in the experiment are refused naming the option or field."""
    out = pkm("run", "veloce_p2p_npd", "--gcode", str(CONTOUR), "--layout", "core",
              cwd=tmp_path)
    assert "--gcode: experiment veloce_p2p_npd has trajectory type 'p2p_quintic'" in \
        one_line_error(out.returncode, out.stderr)
    out = pkm("path", str(CONTOUR), "--experiment", "veloce_gcode_npd", "--plot", "p.txt",
              cwd=tmp_path)
    line = one_line_error(out.returncode, out.stderr)
    assert "--plot: expected a file type matplotlib writes (" in line and "got p.txt" in line
    for field in ("jerk_max_m_s3", "acceleration_max_m_s2"):
        variant = tmp_path / f"{field}.yaml"
        variant.write_text(yaml.safe_dump({"extends": "veloce_gcode_npd",
                                           "trajectory": {field: 0.0}}))
        out = pkm("run", str(variant), "--layout", "core", cwd=tmp_path)
        assert f"trajectory.{field}: must be > 0, got 0.0" in \
            one_line_error(out.returncode, out.stderr)
