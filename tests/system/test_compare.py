"""``pkm compare``: side-by-side metrics, the paper comparison lines, JSON and figure."""

from __future__ import annotations

import json
from pathlib import Path

import yaml
from support import pkm

CONFIG = Path(__file__).resolve().parents[2] / "config" / "experiments"


def test_veloce_comparison_prints_table_2_and_writes_json(tmp_path: Path, ros_domain: int) -> None:
    """Two VELOCE schemes over the first moves: rmse keys per experiment, PNG, and no Table 2
    beside runs that --duration shortened (they are not the paper's experiment)."""
    out = pkm("compare", "veloce_p2p_pd", "veloce_p2p_affpd", "--layout", "core", "--duration",
              "0.6", "--json", "c.json", "--plot", "c.png", cwd=tmp_path, timeout_s=600.0)
    assert out.returncode == 0, out.stderr
    assert "seed 004 Table 2 comparison" not in out.stdout
    assert "(paper figures not shown: veloce_p2p_pd, veloce_p2p_affpd shortened by --duration)" \
        in out.stdout
    results = json.loads((tmp_path / "c.json").read_text())
    assert set(results) == {"veloce_p2p_pd", "veloce_p2p_affpd"}
    assert results["veloce_p2p_affpd"]["rmse_t_cm"] < results["veloce_p2p_pd"]["rmse_t_cm"]
    assert (tmp_path / "c.png").stat().st_size > 10_000


def test_stewart_comparison_in_the_composed_graph(tmp_path: Path, ros_domain: int) -> None:
    """Short Stewart runs through the ROS graph give eq-52 errors per DOF for both schemes."""
    names = []
    for base in ("stewart_sine_cascade", "stewart_sine_cascade_lag"):
        data = yaml.safe_load((CONFIG / f"{base}.yaml").read_text())
        data["metrics"]["skip_s"] = 0.0
        path = tmp_path / f"{base}.yaml"
        path.write_text(yaml.safe_dump(data))
        names.append(str(path))
    out = pkm("compare", *names, "--duration", "0.05", "--json", "c.json", cwd=tmp_path,
              timeout_s=600.0)
    assert out.returncode == 0, out.stderr
    results = json.loads((tmp_path / "c.json").read_text())
    for metrics in results.values():
        assert set(metrics["amplitude_error_pct"]) == {"x", "y", "z", "roll", "pitch", "yaw"}
        assert set(metrics["peak_to_peak_error"]) == {"x", "y", "z", "roll", "pitch", "yaw"}


def test_mixed_metric_sets_are_refused(tmp_path: Path, ros_domain: int) -> None:
    """Comparing a planar p2p run with a VELOCE rmse run is a one-line error."""
    out = pkm("compare", "planar_p2p_computed_torque", "veloce_p2p_pd", "--layout", "core",
              cwd=tmp_path, timeout_s=600.0)
    assert out.returncode == 2
    assert "different metric sets" in out.stderr and "Traceback" not in out.stderr
