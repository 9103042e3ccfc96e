"""The node graph in containers, one per node (docker/compose.yaml): every container exits 0
and the bag is bit-identical to the processes layout's, for our controllers and for a foreign
one in a container of its own. Run by `make containers-test` (PKM_CONTAINERS_TEST=1), which
builds the image first; it uses whatever docker and Compose this machine has."""

from __future__ import annotations

import contextlib
import os
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from pkm_ros.bags.reader import custom_data
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.tools.graph import run_processes

REPO = Path(__file__).resolve().parents[2]
COMPOSE = REPO / "docker" / "compose.yaml"
EXAMPLE_COMPOSE = REPO / "docker" / "compose.example-controller.yaml"
EXAMPLE = REPO / "examples" / "pd_controller.py"
IMAGE = os.environ.get("PKM_IMAGE", "pkm:latest")
GRAPH_TIMEOUT_S = 120.0  # per graph: compose up, the run, every container's exit
WALL_TOPICS = ("/diagnostics",)  # stamped by wall time: only their counts can agree
CONTROLLER_OUTPUTS = ("/pkm/command/", "/pkm/controller/state")  # see assert_same_bags
BAG_OWNER = (4321, 4321)  # as root: whose folder the bags go to, and so whose bags they are


def compose_cli() -> list[str]:
    """Compose v2 (``docker compose``) if present, else v1 (``docker-compose``); one line and
    a failure when there is neither, or no daemon, or no image."""
    if shutil.which("docker") is None:
        pytest.fail("no docker CLI on this machine: install Docker Engine", pytrace=False)
    if subprocess.run(["docker", "info"], capture_output=True).returncode != 0:
        pytest.fail("docker cannot reach its daemon: start dockerd", pytrace=False)
    if subprocess.run(["docker", "image", "inspect", IMAGE], capture_output=True).returncode:
        pytest.fail(f"no image {IMAGE}: run docker/build.sh (make containers-test does)",
                    pytrace=False)
    if os.environ.get("PKM_COMPOSE"):
        return shlex.split(os.environ["PKM_COMPOSE"])
    if subprocess.run(["docker", "compose", "version"], capture_output=True).returncode == 0:
        return ["docker", "compose"]
    if shutil.which("docker-compose"):
        return ["docker-compose"]
    pytest.fail("no Compose: install the docker compose plugin or docker-compose",
                pytrace=False)


@dataclass
class ComposeRun:
    """Exit code of each service's container, their logs, the phases' wall times [s], and
    whether the graph overran GRAPH_TIMEOUT_S (its containers were then stopped)."""

    exit_codes: dict[str, int]
    logs: str
    timings: dict[str, float]
    timed_out: bool

    def check(self, services: tuple[str, ...]) -> None:
        """Exactly these containers ran, every one exited 0, in time."""
        assert not self.timed_out, f"still running after {GRAPH_TIMEOUT_S:g} s\n{self.logs}"
        assert self.exit_codes == dict.fromkeys(services, 0), self.logs


def run_compose(project: str, files: tuple[Path, ...], env: dict[str, str],
                services: tuple[str, ...] = ()) -> ComposeRun:
    """``up -d [services]``, then wait for every container (stopping them all as soon as one
    fails, so a dead node cannot leave the graph hanging), ``logs``, ``down``."""
    cli = [*compose_cli(), "-p", project]
    for path in files:
        cli += ["-f", str(path)]

    def compose(*args: str, check: bool = True) -> str:
        out = subprocess.run([*cli, *args], env=env, capture_output=True, text=True,
                             timeout=GRAPH_TIMEOUT_S)
        if check and out.returncode != 0:
            raise AssertionError(f"{' '.join(args)}: {out.stderr.strip()}")
        return out.stdout

    timings: dict[str, float] = {}
    start = time.monotonic()
    try:
        compose("up", "-d", *services)
        timings["compose up -d"] = time.monotonic() - start
        ids = compose("ps", "-q").split()
        names = dict(zip(ids, subprocess.run(
            ["docker", "inspect", "-f", '{{index .Config.Labels "com.docker.compose.service"}}',
             *ids], capture_output=True, text=True, check=True).stdout.split()))
        deadline = time.monotonic() + GRAPH_TIMEOUT_S
        stopped = timed_out = False
        while True:
            states = subprocess.run(
                ["docker", "inspect", "-f", "{{.State.Status}} {{.State.ExitCode}}", *ids],
                capture_output=True, text=True, check=True).stdout.split("\n")
            codes = {names[i]: int(s.split()[1]) for i, s in zip(ids, states)
                     if s.startswith("exited")}
            if len(codes) == len(ids):
                break
            if not stopped and (any(codes.values()) or time.monotonic() > deadline):
                timed_out = not any(codes.values())
                compose("stop", "-t", "5", check=False)  # every container exits now
                stopped = True
            time.sleep(0.2)
        timings["containers run"] = time.monotonic() - start - timings["compose up -d"]
        logs = compose("logs", "--no-color", check=False)
    finally:
        down = time.monotonic()
        compose("down", "-t", "5", "--remove-orphans", check=False)
        timings["compose down"] = time.monotonic() - down
    return ComposeRun(codes, logs, timings, timed_out)


def compose_env(experiment: str, bags: Path, bag_name: str, duration_s: float | None = None,
                external: str | None = "") -> dict[str, str]:
    """The variables docker/compose.yaml reads; ``external=None`` leaves
    PKM_EXTERNAL_CONTROLLERS to the compose files."""
    env = dict(os.environ)
    env.update(EXPERIMENT=experiment, PKM_IMAGE=IMAGE, PKM_BAGS=str(bags),
               PKM_BAG_NAME=bag_name, PKM_DURATION=str(duration_s or 0), PKM_RATE="0",
               PKM_UID="", PKM_GID="", ROS_DOMAIN_ID=os.environ["ROS_DOMAIN_ID"],
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("PKM_EXTERNAL_CONTROLLERS", None)
    if external is not None:
        env["PKM_EXTERNAL_CONTROLLERS"] = external
    return env


def raw_messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """(bag time, serialized bytes) of every message, per topic, in time order."""
    from rosbags.rosbag2 import Reader

    messages: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(bag) as reader:
        for connection, t_ns, data in reader.messages():
            messages.setdefault(connection.topic, []).append((t_ns, bytes(data)))
    return {topic: sorted(values) for topic, values in messages.items()}


def assert_same_bags(containers: Path, processes: Path, experiment: Experiment) -> None:
    """Every topic holds the same messages, byte for byte, at the same bag times (sim time);
    the wall-time stamped ones the same number of messages. Known race, not the containers':
    the controllers' outputs of the last step (their state, and the answer to the final
    state) may be missing from either bag, since a controller node exits on the plant's end
    of run without waiting for the recorder's acknowledgements (the plant and the trajectory
    wait); where both bags hold one, it is the same."""
    a, b = raw_messages(containers), raw_messages(processes)
    assert sorted(a) == sorted(b)
    last_ns = (experiment.n_steps - 1) * experiment.period_ns
    for topic in b:
        if topic in WALL_TOPICS:
            assert len(a[topic]) == len(b[topic]), topic
        elif topic.startswith(CONTROLLER_OUTPUTS):
            early_a = [m for m in a[topic] if m[0] < last_ns]
            early_b = [m for m in b[topic] if m[0] < last_ns]
            assert early_a == early_b, (topic, len(early_a), len(early_b))
            late_a = {m for m in a[topic] if m[0] >= last_ns}
            late_b = {m for m in b[topic] if m[0] >= last_ns}
            stamps = {t for t, _ in late_a} & {t for t, _ in late_b}
            assert {m for m in late_a if m[0] in stamps} == \
                {m for m in late_b if m[0] in stamps}, topic
        else:
            assert a[topic] == b[topic], (topic, len(a[topic]), len(b[topic]))


def bags_folder(tmp_path: Path) -> tuple[Path, tuple[int, int]]:
    """The folder compose mounts for the recorder, and whose its bags must be: a folder of
    uid 4321 when the test runs as root (the recorder must hand the bag over), else ours."""
    bags = tmp_path / "bags"
    bags.mkdir()
    if os.geteuid() == 0:
        os.chown(bags, *BAG_OWNER)
        return bags, BAG_OWNER
    return bags, (os.getuid(), os.getgid())


def assert_owned_by(bag: Path, owner: tuple[int, int]) -> None:
    for path in (bag, *bag.rglob("*")):
        assert (path.stat().st_uid, path.stat().st_gid) == owner, path


@contextlib.contextmanager
def example_controller() -> Iterator[subprocess.Popen[bytes]]:
    """examples/pd_controller.py on this host as node my_pd (the processes-layout reference)."""
    process = subprocess.Popen([sys.executable, str(EXAMPLE), "--ros-args", "-r",
                                "__node:=my_pd"], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT)
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()


NODES = ("plant", "trajectory", "controller", "recorder")
# planar at its full length (seed 001, 2 kHz); VELOCE (10 kHz) for its first 2500 steps, in
# which its controller switches from PD to AFFPD (at 0.2 s)
CASES = [("planar_p2p_computed_torque", None, "computed_torque"),
         ("veloce_p2p_pd_to_affpd", 0.25, "pd")]


@pytest.mark.parametrize(("name", "duration_s", "scheme"), CASES, ids=[c[0] for c in CASES])
def test_four_containers_give_the_processes_layouts_bag(
        name: str, duration_s: float | None, scheme: str, ros_domain: int, tmp_path: Path,
        phase_times) -> None:
    """Four containers, plant, trajectory, <scheme>_controller and recorder, all exit 0; the
    bag (the invoking user's) equals the processes layout's byte for byte and regresses
    bit-identical against the scheme."""
    experiment = load_experiment(name)
    if duration_s is not None:
        experiment = experiment.with_overrides(duration_s=duration_s)
    start = time.monotonic()
    reference = run_processes(experiment, tmp_path / "processes" / "bag", timeout_s=120.0)
    processes_s = time.monotonic() - start
    assert reference.ok, reference.message
    bags, owner = bags_folder(tmp_path)
    run = run_compose(f"pkmtest{ros_domain}", (COMPOSE,),
                      compose_env(name, bags, "containers", duration_s), services=NODES)
    run.check(NODES)
    bag = bags / "containers"
    assert f"{scheme}_controller --ros-args -r __node:=controller" in run.logs
    assert_same_bags(bag, tmp_path / "processes" / "bag", experiment)
    assert_owned_by(bag, owner)
    start = time.monotonic()
    out = subprocess.run([str(Path(sys.executable).parent / "pkm"), "regress", str(bag),
                          "--controller", scheme], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    assert out.stdout.strip() == f"identical: {experiment.n_steps + 1} commands" or \
        out.stdout.strip() == f"identical: {experiment.n_steps} commands", out.stdout
    phase_times(name, {"processes layout": processes_s, **run.timings,
                       "regress": time.monotonic() - start})


def test_two_controllers_in_two_containers(ros_domain: int, tmp_path: Path,
                                           phase_times) -> None:
    """A plain ``up`` of ARROW's finishing stroke (5 kHz, first 250 steps): the parallel
    module's and the turntable's controllers each in a container (controller, controller_2,
    both pidff_controller under their node names); every container exits 0, and the bag
    equals the processes layout's."""
    name = "arrow_pyramid_pidff_pass"
    experiment = load_experiment(name).with_overrides(duration_s=0.05)
    start = time.monotonic()
    assert run_processes(experiment, tmp_path / "processes" / "bag", timeout_s=120.0).ok
    processes_s = time.monotonic() - start
    bags, _ = bags_folder(tmp_path)
    run = run_compose(f"pkmtest{ros_domain}", (COMPOSE,),
                      compose_env(name, bags, "containers", 0.05))
    run.check(("plant", "trajectory", "controller", "controller_2", "recorder"))
    for node in ("module_controller", "turntable_controller"):
        assert f"pidff_controller --ros-args -r __node:={node}" in run.logs
    assert_same_bags(bags / "containers", tmp_path / "processes" / "bag", experiment)
    phase_times(f"{name} (two controllers)", {"processes layout": processes_s, **run.timings})


def test_a_foreign_controller_in_its_own_container(ros_domain: int, tmp_path: Path,
                                                   phase_times) -> None:
    """The README's example controller (my_pd) in its own container drives our plant,
    trajectory and recorder containers (ours not started): the four containers all exit 0,
    and the bag equals the processes layout's with the example on the host, its commands
    included."""
    experiment = load_experiment("planar_p2p_pid")
    start = time.monotonic()
    with example_controller() as controller:
        reference = run_processes(experiment, tmp_path / "processes" / "bag",
                                  external_controllers=("my_pd",), timeout_s=120.0)
        assert reference.ok, reference.message
        assert controller.wait(timeout=20.0) == 0
    processes_s = time.monotonic() - start
    bags, owner = bags_folder(tmp_path)
    # docker/compose.example-controller.yaml names my_pd as the external controller
    env = compose_env("planar_p2p_pid", bags, "containers", external=None)
    run = run_compose(f"pkmtest{ros_domain}", (COMPOSE, EXAMPLE_COMPOSE), env)
    run.check(("plant", "trajectory", "recorder", "my_pd"))
    bag = bags / "containers"
    assert custom_data(bag)["pkm/command_publishers"] == "my_pd"
    assert_same_bags(bag, tmp_path / "processes" / "bag", experiment)
    assert_owned_by(bag, owner)
    phase_times("planar_p2p_pid, foreign my_pd", {"processes layout": processes_s,
                                                  **run.timings})
