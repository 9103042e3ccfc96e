"""Bags end to end: ``pkm run --bag`` in every storage and compression, read by two
independent readers; the committed reference bags regress identically; the refresh script."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from numpy.testing import assert_array_equal
from support import bag_info, pkm

from pkm_ros.core.experiment import load_experiment

REPO = Path(__file__).resolve().parents[2]
BAGS = REPO / "bags"
REFERENCE_BAGS = sorted(p.name for p in BAGS.iterdir() if (p / "metadata.yaml").is_file())


@pytest.mark.parametrize("storage, compression", [("mcap", "none"), ("mcap", "zstd"),
                                                  ("sqlite3", "none"), ("sqlite3", "zstd")])
def test_run_records_every_loop_topic_in_each_storage(tmp_path: Path, ros_domain: int,
                                                      storage: str, compression: str) -> None:
    """`pkm run --bag` writes a v9 bag whose loop traces equal the pure-core run bit for bit."""
    from rosbags.rosbag2 import Reader

    from pkm_ros.bags.reader import read_record
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.core.simulate import simulate

    out = pkm("run", "planar_p2p_computed_torque", "--duration", "0.08", "--bag", "bag",
              "--storage", storage, "--compression", compression, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    bag = tmp_path / "bag"
    info = bag_info(bag)
    assert info["version"] == 9 and info["storage_identifier"] == storage
    expected_mode = "message" if (storage, compression) == ("sqlite3", "zstd") else ""
    assert (info["compression_mode"], info["compression_format"]) == \
        (expected_mode, "zstd" if expected_mode else "")
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in info["topics_with_message_count"]}
    assert counts["/pkm/encoder_state"] == 161 and counts["/pkm/command/effort"] == 160
    assert counts["/clock"] == 81 and counts["/pkm/truth/pose"] == 161
    assert counts["/pkm/reference/joint"] >= 2 and counts["/diagnostics"] >= 2
    for entry in info["topics_with_message_count"]:
        (offered,) = entry["topic_metadata"]["offered_qos_profiles"]
        assert (offered["reliability"], offered["durability"]) == ("reliable", "transient_local")
    assert "pkm/experiment_yaml" in info["custom_data"]
    with Reader(bag) as reader:
        assert sum(1 for _ in reader.messages()) == info["message_count"]
    experiment = load_experiment("planar_p2p_computed_torque").with_overrides(duration_s=0.08)
    core = simulate(experiment)
    record = read_record(bag, ("x", "y"), "effort")
    assert_array_equal(record.encoder, core.encoder)
    assert_array_equal(record.command[:-1], core.command[:-1])
    assert_array_equal(record.truth_X, core.truth_X)
    if storage == "mcap":
        from mcap.reader import make_reader
        from mcap_ros2.decoder import DecoderFactory

        (file,) = bag.glob("*.mcap")
        with open(file, "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            assert reader.get_header().profile == "ros2"
            summary = reader.get_summary()
            assert {c.compression for c in summary.chunk_indexes} == \
                {"zstd" if compression == "zstd" else ""}
            assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
            assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
            states = [m.position[0] for _, _, _, m in
                      reader.iter_decoded_messages(topics=["/pkm/encoder_state"])]
        assert_array_equal(states, core.encoder[:, 0])


def test_reference_bags_cover_every_planar_scheme_and_stay_small() -> None:
    """bags/ holds every planar scheme and both H-4 tests, each self-contained, < 1.5 MB in
    total (100 steps each, VELOCE's eight 50: the loop-closure forces and motor currents
    recorded since the one plant add about 15 % per bag, ARROW's two-controller bag 127 KiB)."""
    assert {"planar_p2p_computed_torque", "planar_p2p_pid", "planar_open_loop_force",
            "h4_sphere_circle_id", "h4_ellipse_impedance"} <= set(REFERENCE_BAGS)
    total = sum(f.stat().st_size for name in REFERENCE_BAGS for f in (BAGS / name).iterdir())
    assert total < 1.5e6, total
    for name in REFERENCE_BAGS:
        embedded = yaml.safe_load(bag_info(BAGS / name)["custom_data"]["pkm/experiment_yaml"])
        assert embedded["name"] == name


@pytest.mark.parametrize("name", REFERENCE_BAGS)
def test_pkm_regress_on_each_reference_bag_is_identical(name: str, ros_domain: int, capfd) -> None:
    """`pkm regress bags/NAME --controller <its scheme>`: exit 0, every command identical
    (with several controllers, as ARROW's module and turntable, all of them run)."""
    from pkm_ros.tools.cli import main

    bag = BAGS / name
    info = bag_info(bag)
    embedded = yaml.safe_load(info["custom_data"]["pkm/experiment_yaml"])
    scheme = (embedded["controllers"][0] if "controllers" in embedded else
              embedded["controller"])["scheme"]
    commands = sum(t["message_count"] for t in info["topics_with_message_count"]
                   if t["topic_metadata"]["name"].startswith("/pkm/command/"))
    assert commands >= 50  # VELOCE: 50 steps; the others 100
    status = main(["regress", str(bag), "--controller", scheme])
    output = capfd.readouterr()
    assert status == 0, output.err
    assert output.out.strip() == f"identical: {commands} commands"


@pytest.mark.parametrize("name", REFERENCE_BAGS)
def test_pkm_report_on_each_reference_bag_gives_the_metrics_of_its_window(
        name: str, tmp_path: Path, capfd) -> None:
    """`pkm report bags/NAME`: exit 0; for a bag shorter than its run, the partial notice and
    one line per missing metric; the window's metrics in the table and JSON, and the figure.
    A bag of the whole run (planar_open_loop_force: 50 ms) reports without a notice."""
    from pkm_ros.tools.cli import main

    status = main(["report", str(BAGS / name), "--metrics-json", str(tmp_path / "m.json"),
                   "--plot", str(tmp_path / "m.png")])
    output = capfd.readouterr()
    assert status == 0, output.err
    info = bag_info(BAGS / name)
    end_s = info["duration"]["nanoseconds"] * 1e-9
    metrics = json.loads((tmp_path / "m.json").read_text())
    if end_s >= load_experiment(name).duration_s - 1e-9:  # the bag holds the whole run
        assert "partial" not in metrics and "partial:" not in output.out
        assert (tmp_path / "m.png").stat().st_size > 10_000
        return
    assert f"partial: the bag covers t = 0-{end_s:.4g} s of the experiment's" in output.out
    partial = metrics.pop("partial")
    assert partial["recorded_s"] == [0.0, pytest.approx(end_s)]
    for missing in partial["unavailable"]:
        assert missing not in metrics
        assert f"unavailable: {missing} needs " in output.out
    assert metrics.keys() - {"skip_s"}, "no metric computed"
    assert (tmp_path / "m.png").stat().st_size > 10_000


def test_refresh_script_regenerates_a_bag_that_regresses(tmp_path: Path, ros_domain: int) -> None:
    """scripts/refresh_reference_bags.py records N steps at full rate and indexes the result."""
    out = subprocess.run([sys.executable, str(REPO / "scripts" / "refresh_reference_bags.py"),
                          "planar_p2p_pid", "--steps", "40", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=300, env=dict(os.environ))
    assert out.returncode == 0, out.stdout + out.stderr
    assert "planar_p2p_pid" in out.stdout and " ok " in out.stdout
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in bag_info(tmp_path / "planar_p2p_pid")["topics_with_message_count"]}
    assert counts["/pkm/encoder_state"] == 41 and counts["/pkm/command/effort"] == 40
    index = (tmp_path / "README.md").read_text()
    assert "| `planar_p2p_pid` | planar2dof, pid, 2000 Hz, 40 steps (20 ms), 40 commands" in index


def test_bench_reports_the_composed_layout_with_and_without_recording(ros_domain: int) -> None:
    """`pkm bench` measures composed_recording beside composed, in the documented JSON shape,
    each step split into plant, controller and transport and glue, the composed layout's
    beside its measured floor."""
    from pkm_ros.tools.bench import run_bench

    figures = run_bench(duration_s=0.02, rates_hz=(2000.0,),
                        layouts=("core", "composed", "composed_recording"), only=("planar2dof",))
    for layout in ("composed", "composed_recording"):
        entry = figures["planar2dof"][layout]["2000"]
        assert entry["real_time_factor"] > 0 and entry["steps_per_s"] > 0, entry
        # the step's split adds up, the plant and controller costs taken from the core row
        assert entry["plant_step_us"] == figures["planar2dof"]["core"]["2000"]["plant_step_us"]
        assert abs(entry["plant_step_us"] + entry["controller_update_us"] +
                   entry["transport_glue_us"] - 1e6 / entry["steps_per_s"]) < 1e-6
    assert figures["planar2dof"]["composed"]["2000"]["floor_round_trip_us"] > 0
