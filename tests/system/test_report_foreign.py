"""``pkm report`` names the controller node(s) that drove a bag's run and the commands the
plant rejected, and prints the paper's figures only for the experiment's own controller.

The bags' custom data is edited in metadata.yaml: that is where the bag reader
(``bags.reader.custom_data``: rosbags' directory reader) takes it from for a closed bag; the
MCAP ``pkm`` metadata record written at open is only read back by ``reindex``.
"""

from __future__ import annotations

import re
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from support import pkm

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "bags" / "planar_p2p_pid"  # partial: 100 of the run's steps
MULTI = REPO / "bags" / "arrow_pyramid_pidff_pass"  # module_controller + turntable_controller
PAPER_TITLE = "planar_p2p_computed_torque (paper figures: seed 001 Table II"
PUBLISHERS = "pkm/command_publishers"


@pytest.fixture(scope="module")
def complete(tmp_path_factory: pytest.TempPathFactory, module_ros_domain: int) -> Path:
    """A complete run of the experiment Table II is for (the reference bags are partial: no
    paper figures)."""
    root = tmp_path_factory.mktemp("report_foreign")
    out = pkm("run", "planar_p2p_computed_torque", "--bag", "bag", cwd=root)
    assert out.returncode == 0, out.stderr
    return root / "bag"


def copy_with_publishers(source: Path, bag: Path, publishers: str | None) -> Path:
    """A copy of ``source`` whose metadata.yaml custom data says ``pkm/command_publishers``
    (the key removed when None)."""
    shutil.copytree(source, bag)
    set_publishers(bag, publishers)
    return bag


def set_publishers(bag: Path, publishers: str | None) -> None:
    """Edit the bag's metadata.yaml custom data ``pkm/command_publishers`` (the key the
    recorder writes at close)."""
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    custom = meta["rosbag2_bagfile_information"]["custom_data"]
    custom.pop(PUBLISHERS, None)
    if publishers is not None:
        custom[PUBLISHERS] = publishers
    (bag / "metadata.yaml").write_text(yaml.safe_dump(meta))


def report(bag: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """``pkm report BAG`` in this process: (status, stdout)."""
    from pkm_ros.tools.cli import main

    status = main(["report", str(bag)])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    return status, captured.out


def with_rejections(source: Path, bag: Path, rejections: list[tuple[int, str]]) -> None:
    """``source``'s messages plus one plant WARN status per (step stamp [ns], reason), as the
    plant publishes them, and its end-of-run status counting them."""
    from rosbags.typesys import Stores, get_typestore

    from pkm_ros.bags import open_bag
    from pkm_ros.bags.contents import bag_topics, iter_raw
    from pkm_ros.bags.reader import custom_data

    typestore = get_typestore(Stores.ROS2_JAZZY)
    types = typestore.types
    msgtype = "diagnostic_msgs/msg/DiagnosticArray"

    def diagnostics(t_ns: int, level: int, message: str, values: dict[str, str]) -> bytes:
        header = types["std_msgs/msg/Header"](
            stamp=types["builtin_interfaces/msg/Time"](sec=t_ns // 10**9,
                                                       nanosec=t_ns % 10**9), frame_id="")
        status = types["diagnostic_msgs/msg/DiagnosticStatus"](
            level=level, name="plant", message=message, hardware_id="",
            values=[types["diagnostic_msgs/msg/KeyValue"](key=k, value=v)
                    for k, v in values.items()])
        return bytes(typestore.serialize_cdr(types[msgtype](header=header, status=[status]),
                                             msgtype))

    entries: list[tuple[int, str, bytes]] = []
    for topic, t_ns, raw in iter_raw(source, {t.name for t in bag_topics(source)}):
        if topic == "/diagnostics":
            (status,) = typestore.deserialize_cdr(raw, msgtype).status
            values: dict[str, Any] = {kv.key: kv.value for kv in status.values}
            if "rejected_commands" in values:
                values["rejected_commands"] = str(len(rejections))
            raw = diagnostics(t_ns, status.level, status.message, values)
        entries.append((t_ns, topic, bytes(raw)))
    for i, (t_ns, reason) in enumerate(rejections):
        message = (f"command at t = {t_ns * 1e-9:.6f} s rejected: {reason}; holding the last "
                   "safe command")
        entries.append((t_ns, "/diagnostics",
                        diagnostics(t_ns, 1, message, {"rejected_commands": str(i + 1)})))
    with open_bag(bag, "mcap", "zstd", custom_data(source)) as writer:
        ids = {t.name: writer.add_topic(t.name, t.msgtype) for t in bag_topics(source)}
        for t_ns, topic, raw in sorted(entries, key=lambda entry: entry[0]):
            writer.write(ids[topic], t_ns, raw)


def test_a_foreign_controller_names_the_run_not_the_experiments_scheme(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Reference bag, pkm/command_publishers "my_pd": the header and the controller line name
    my_pd, not the experiment's pid; no rejections."""
    bag = copy_with_publishers(REFERENCE, tmp_path / "bag", "my_pd")
    status, out = report(bag, capsys)
    assert status == 0
    lines = out.splitlines()
    assert lines[0] == (f"planar_p2p_pid: planar2dof, driven by my_pd (not the experiment's "
                        f"pid), 2000 Hz, 100 steps recorded (bag: {bag})")
    assert lines[1] == "controller: my_pd, not the experiment's own controller (pid)"
    assert lines[2] == "rejected commands: 0"


def test_a_bag_without_command_publishers_says_the_controller_is_unknown(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """No pkm/command_publishers key (a bag recorded before the recorder stored it):
    "controller: unknown (bag recorded before ...)"."""
    bag = copy_with_publishers(REFERENCE, tmp_path / "bag", None)
    status, out = report(bag, capsys)
    assert status == 0
    assert out.splitlines()[1] == ("controller: unknown (bag recorded before pkm stored the "
                                   "command publishers in its custom data)")


def test_the_experiments_own_controller_nodes_are_recognised_in_any_order(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """ARROW's two controllers listed the other way round, one with its root namespace: the
    experiment's own; one of them with a foreign node: not."""
    bag = copy_with_publishers(MULTI, tmp_path / "bag", "/turntable_controller, "
                                                        "module_controller")
    _, out = report(bag, capsys)
    assert ("controller: turntable_controller (pidff), module_controller (pidff), the "
            "experiment's own") in out.splitlines()
    assert ", pidff, 5000 Hz, 100 steps recorded" in out.splitlines()[0]
    set_publishers(bag, "module_controller,turntable_controller,my_pd")
    _, out = report(bag, capsys)
    assert ("controller: module_controller, turntable_controller, my_pd, not the experiment's "
            "own module_controller (pidff), turntable_controller (pidff)") in out.splitlines()


def test_report_counts_rejected_commands_and_gives_the_last_reason(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Two plant rejection warnings and the end-of-run status counting them: "rejected
    commands: 2" with the second warning's step time and reason."""
    bag = tmp_path / "bag"
    with_rejections(REFERENCE, bag, [(1_500_000, "effort of d1 is nan"),
                                     (20_000_000, "unknown actuator name 'd9'")])
    set_publishers(bag, "controller")
    status, out = report(bag, capsys)
    assert status == 0
    assert ("rejected commands: 2; last at t = 0.020000 s: unknown actuator name 'd9'"
            in out.splitlines())
    assert "controller: controller (pid), the experiment's own" in out.splitlines()


def test_rejections_without_an_end_of_run_status_are_counted_so_far(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A bag cut before the end: the running count of the last warning, said to be so far."""
    from pkm_ros.bags import open_bag
    from pkm_ros.bags.contents import bag_topics, iter_raw
    from pkm_ros.bags.reader import custom_data

    full = tmp_path / "full"
    with_rejections(REFERENCE, full, [(1_500_000, "effort of d1 is inf")])
    cut = tmp_path / "cut"
    with open_bag(cut, "mcap", "none", custom_data(full)) as writer:
        ids = {t.name: writer.add_topic(t.name, t.msgtype) for t in bag_topics(full)}
        for topic, t_ns, raw in iter_raw(full, set(ids)):
            if t_ns <= 25_000_000:
                writer.write(ids[topic], t_ns, raw)
    _, out = report(cut, capsys)
    assert ("rejected commands: 1 so far (the bag holds no end-of-run status); last at "
            "t = 0.001500 s: effort of d1 is inf") in out.splitlines()


@pytest.mark.parametrize("publishers, paper, reason", [
    ("controller", True, None),
    ("/controller", True, None),
    ("my_pd", False, "the run was driven by my_pd, not by the experiment's own controller "
                     "node controller"),
    ("controller,my_pd", False, "the run was driven by controller, my_pd, not by the "
                                "experiment's own controller node controller"),
    (None, False, "the bag does not record which controller drove the run"),
])
def test_paper_figures_only_for_a_run_of_the_experiments_own_controller(
        complete: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
        publishers: str | None, paper: bool, reason: str | None) -> None:
    """A complete run: the paper column beside the metrics only when the experiment's own
    controller node drove it; otherwise the metrics alone, titled with why."""
    bag = copy_with_publishers(complete, tmp_path / "bag", publishers)
    status, out = report(bag, capsys)
    assert status == 0
    assert "settling_time_ms.x" in out
    if paper:
        assert PAPER_TITLE in out
        assert re.search(r"^metric +ours +paper", out, re.MULTILINE)
    else:
        assert f"planar_p2p_computed_torque (paper figures not shown: {reason})" in \
            out.splitlines()
        assert PAPER_TITLE not in out
        assert not re.search(r"^metric +ours +paper", out, re.MULTILINE)


def test_the_recorder_stores_the_experiments_controller_for_a_pkm_run(complete: Path) -> None:
    """The bag `pkm run` wrote names its own controller node (what the other cases edit)."""
    from pkm_ros.bags.reader import custom_data

    assert custom_data(complete)[PUBLISHERS] == "controller"


def test_the_cli_report_of_a_foreign_run_is_labelled_end_to_end(
        complete: Path, tmp_path: Path) -> None:
    """`pkm report` as a command: foreign controller, rejected count, no paper column."""
    copy_with_publishers(complete, tmp_path / "bag", "my_pd")
    out = pkm("report", "bag", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("planar_p2p_computed_torque: planar2dof, driven by my_pd (not "
                                 "the experiment's computed_torque), 2000 Hz, 400 steps "
                                 "recorded")
    assert "\nrejected commands: 0\n" in out.stdout
    assert PAPER_TITLE not in out.stdout


def copy_without(source: Path, bag: Path, dropped: set[str],
                 keep: Callable[[str, int], bool] = lambda topic, t_ns: True) -> Path:
    """A copy of ``source`` without the topics ``dropped`` (and without the messages ``keep``
    refuses), its custom data kept."""
    from pkm_ros.bags import open_bag
    from pkm_ros.bags.contents import bag_topics, iter_raw
    from pkm_ros.bags.reader import custom_data

    with open_bag(bag, "mcap", "none", custom_data(source)) as writer:
        ids = {t.name: writer.add_topic(t.name, t.msgtype) for t in bag_topics(source)
               if t.name not in dropped}
        for topic, t_ns, raw in iter_raw(source, set(ids)):
            if keep(topic, t_ns):
                writer.write(ids[topic], t_ns, raw)
    return bag


def test_a_bag_without_commands_is_an_error_not_a_metrics_table(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The reference bag without its command topic (a recorder that never heard the
    controller): report says the bag holds no commands and exits 1; with the commands of
    some steps removed, it says how many states have none."""
    from pkm_interfaces_py import topics

    status, out = report(copy_without(REFERENCE, tmp_path / "none",
                                      {topics.command_topic("effort")}), capsys)
    assert status == 1
    assert any(line.startswith("pkm: the bag holds no commands") for line in out.splitlines())
    command = topics.command_topic("effort")
    status, out = report(copy_without(
        REFERENCE, tmp_path / "some", set(),
        lambda topic, t_ns: topic != command or t_ns not in (5_000_000, 10_000_000)), capsys)
    assert "pkm: 2 of the 100 recorded states that had an answer have no command in the bag" \
        in out.splitlines(), out
