"""The ``pkm`` CLI end to end: run, metrics JSON, plot, bag, and one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from support import bag_info, one_line_error, pkm


def test_run_writes_metrics_json_plot_and_a_readable_bag(tmp_path: Path, ros_domain: int) -> None:
    """``pkm run`` prints the Table II comparison and writes JSON metrics, a PNG and an MCAP bag."""
    out = pkm("run", "planar_p2p_computed_torque", "--metrics-json", "m.json", "--plot",
              "fig.png", "--bag", "bag", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "settling_time_ms.x" in out.stdout and "34.4" in out.stdout
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert set(metrics["settling_time_ms"]) == {"x", "y"}
    assert set(metrics["endpoint_error_um"]) == {"x", "y"}
    assert {"rms_joint_error_um", "peak_force_n"} <= set(metrics)
    assert metrics["settling_time_ms"]["x"] <= 34.4 and metrics["endpoint_error_um"]["y"] < 2.73
    assert (tmp_path / "fig.png").stat().st_size > 10_000
    info = bag_info(tmp_path / "bag")
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["custom_data"]["pkm/contract_version"] == "2"
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert topics["/pkm/encoder_state"]["message_count"] == 401
    assert topics["/pkm/command/effort"]["message_count"] == 400
    (offered,) = topics["/pkm/encoder_state"]["topic_metadata"]["offered_qos_profiles"]
    assert (offered["reliability"], offered["durability"]) == ("reliable", "transient_local")


def test_run_shorter_than_the_motion_gives_the_metrics_it_can(tmp_path: Path,
                                                               ros_domain: int) -> None:
    """A run cut before the motion ends exits 0, says which metrics need a longer run and
    why, and writes the others with a ``partial`` entry."""
    out = pkm("run", "planar_p2p_pid", "--layout", "core", "--duration", "0.05",
              "--metrics-json", "m.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "partial: the run covers t = 0-0.05 s" in out.stdout
    assert "unavailable: settling_time_ms needs the record past the end of the motion" in \
        out.stdout
    metrics = json.loads((tmp_path / "m.json").read_text())
    assert "settling_time_ms" not in metrics and metrics["rms_joint_error_um"]["d1"] > 0.0
    assert metrics["partial"]["unavailable"].keys() == {"settling_time_ms", "endpoint_error_um"}


def test_bag_opens_with_the_independent_mcap_reader(tmp_path: Path, ros_domain: int) -> None:
    """The mcap + mcap-ros2-support packages decode the recorded encoder states."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = pkm("run", "planar_p2p_computed_torque", "--duration", "0.08", "--bag", "bag",
              cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    (mcap_file,) = (tmp_path / "bag").glob("*.mcap")
    with open(mcap_file, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        states = [m for _, _, _, m in reader.iter_decoded_messages(topics=["/pkm/encoder_state"])]
    assert len(states) == 161
    assert list(states[0].name) == ["d1", "d3"]
    assert abs(states[0].position[0] - 0.0795009) < 1e-6


@pytest.mark.parametrize("args, message", [
    (["run", "nope"], "unknown experiment 'nope'"),
    (["run", "planar_p2p_computed_torque", "--rate", "-5"], "--rate: must be > 0"),
])
def test_bad_arguments_give_one_line(tmp_path: Path, ros_domain: int, args: list[str],
                                     message: str) -> None:
    """Unknown experiments and invalid flags are one line on stderr, exit code 2."""
    out = pkm(*args, cwd=tmp_path)
    assert message in one_line_error(out.returncode, out.stderr)


def test_malformed_yaml_gives_one_line(tmp_path: Path, ros_domain: int) -> None:
    """A YAML syntax error names the file and line."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: planar2dof\ncontroller: {scheme: pid\n")
    out = pkm("run", str(bad), cwd=tmp_path)
    assert "malformed YAML" in one_line_error(out.returncode, out.stderr)


@pytest.mark.parametrize("changes, message", [
    ({"robot": "nope"}, "unknown robot 'nope'"),
    ({"controller": {"scheme": "nope", "gains": {}}}, "unknown control scheme 'nope'"),
    ({"controller": {"scheme": "computed_torque",
                     "gains": {"natural_frequency_rad_s": 377.0, "damping_ratio": 1.0,
                               "ki": 1.0e9}}}, "K_i < K_d K_p"),
    ({"controller": {"scheme": "pid", "gains": {"kp": -3.0}}}, "kp: values must be >= 0"),
    ({"trajectory": {"type": "p2p_quintic", "segment_duration_s": 0.07,
                     "waypoints": [[0.1095, 0.073246], [0.09, 0.0735]]}}, "outside"),
    ({"trajectory": {"type": "p2p_quintic", "segment_duration_s": 0.07}}, "waypoints"),
])
def test_bad_experiments_are_refused_before_the_run(tmp_path: Path, ros_domain: int,
                                                    write_experiment, changes: dict,
                                                    message: str) -> None:
    """Unknown robot/scheme, unstable or negative gains, unreachable targets: one line, no bag."""
    path = write_experiment("planar_p2p_computed_torque", **changes)
    out = pkm("run", str(path), "--bag", "bag", cwd=tmp_path)
    line = one_line_error(out.returncode, out.stderr)
    assert message in line
    assert not (tmp_path / "bag").exists()


def test_bench_json_has_the_documented_shape(tmp_path: Path, ros_domain: int) -> None:
    """``pkm bench --json`` writes {robot: {layout: {rate_hz: {real_time_factor, steps_per_s}}}}."""
    out = pkm("bench", "--duration", "0.02", "--rates", "2000", "--only", "planar2dof", "--json",
              "b.json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    figures = json.loads((tmp_path / "b.json").read_text())
    for layout in ("core", "composed", "processes"):
        entry = figures["planar2dof"][layout]["2000"]
        assert entry["real_time_factor"] > 0 and entry["steps_per_s"] > 0


def test_end_stop_stops_the_run_and_leaves_a_readable_bag(tmp_path: Path, ros_domain: int,
                                                          write_experiment) -> None:
    """A run driven into an end stop exits 1 naming the event; its bag is complete to that step."""
    from pkm_ros.bags.reader import read_record

    path = write_experiment("planar_p2p_computed_torque", duration_s=1.0, controller={
        "scheme": "pid", "gains": {"kp": 1.0, "output_lower": [20.0, -1.0],
                                   "output_upper": [40.0, 1.0]}})
    out = pkm("run", str(path), "--bag", "bag", cwd=tmp_path)
    assert out.returncode == 1, out.stderr
    assert "d1 hit its end stop" in out.stderr
    record = read_record(tmp_path / "bag", ("x", "y"), "effort")
    assert record.status["level"] == "ERROR"
    assert 10 < len(record.t_s) < 2001
    assert record.truth_q[-1, 0] > 0.0995


@pytest.mark.parametrize("experiment", ["planar_p2p_computed_torque", "stewart_sine_cascade"])
def test_metrics_json_is_byte_identical_in_every_layout(tmp_path: Path, ros_domain: int,
                                                        experiment: str) -> None:
    """``--metrics-json`` of the core, composed and processes layouts is the same file, byte
    for byte: every figure, the loop-closure gap and the ratings included, at full precision
    through the wire."""
    files = {}
    for layout in ("core", "composed", "processes"):
        out = pkm("run", experiment, "--layout", layout, "--duration", "0.02",
                  "--metrics-json", f"{layout}.json", cwd=tmp_path)
        assert out.returncode == 0, (layout, out.stderr)
        files[layout] = (tmp_path / f"{layout}.json").read_bytes()
    assert files["composed"] == files["core"]
    assert files["processes"] == files["core"]
    assert b"max_loop_closure_gap_m" in files["core"]
