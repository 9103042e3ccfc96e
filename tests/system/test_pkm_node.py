"""docker/pkm_node.py, the entry point of every container of docker/compose.yaml: each node
gets the processes layout's parameters and the executable of its role or scheme (checked on
the host with ``--print``; `make containers-test` runs the containers)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
import yaml

from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.graph import node_parameters

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def pkm_node():
    spec = importlib.util.spec_from_file_location("pkm_node", REPO / "docker" / "pkm_node.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["pkm_node"] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules["pkm_node"]


def printed(pkm_node, capsys, monkeypatch, env: dict[str, str], *args: str):
    """(parameters, command) that ``pkm-node ARGS --print`` shows under ``env``."""
    for key in ("PKM_EXTERNAL_CONTROLLERS", "PKM_DURATION", "PKM_RATE"):
        monkeypatch.delenv(key, raising=False)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    assert pkm_node.main([*args, "--print"]) == 0
    lines = capsys.readouterr().out.splitlines()
    return yaml.safe_load("\n".join(lines[:-1]))["/**"]["ros__parameters"], lines[-1].split()


@pytest.mark.parametrize(("role", "name", "executable"), [
    ("plant", "plant", "plant"), ("trajectory", "trajectory", "trajectory"),
    ("recorder", "recorder", "recorder"),
    ("controller", "controller", "computed_torque_controller")])
def test_each_role_gets_the_processes_layouts_parameters(
        pkm_node, capsys, monkeypatch, role: str, name: str, executable: str) -> None:
    env = {"EXPERIMENT": "planar_p2p_computed_torque", "PKM_BAG_NAME": "run1"}
    params, command = printed(pkm_node, capsys, monkeypatch, env, role)
    expected = node_parameters(load_experiment("planar_p2p_computed_torque"),
                               Path("/bags/run1"))[name]
    assert params == expected
    assert command == [executable, "--ros-args", "-r", f"__node:={name}", "--params-file",
                       f"/tmp/pkm-params/{name}.yaml"]


def test_duration_and_external_controllers_reach_every_node(pkm_node, capsys,
                                                            monkeypatch) -> None:
    env = {"EXPERIMENT": "planar_p2p_pid", "PKM_BAG_NAME": "b", "PKM_DURATION": "0.05",
           "PKM_EXTERNAL_CONTROLLERS": "my_pd"}
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=0.05)
    expected = node_parameters(experiment, Path("/bags/b"), external_controllers=("my_pd",))
    for role in ("plant", "trajectory", "recorder"):
        assert printed(pkm_node, capsys, monkeypatch, env, role)[0] == expected[role]
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    assert pkm_node.main(["controller"]) == 0  # ours does not run
    assert "external controllers (my_pd) drive planar_p2p_pid" in capsys.readouterr().err


def test_the_second_controller_slot(pkm_node, capsys, monkeypatch) -> None:
    """controller --index 2 is ARROW's turntable controller under its node name, and an
    immediate exit 0 for an experiment with one controller."""
    env = {"EXPERIMENT": "arrow_pyramid_pidff_pass", "PKM_BAG_NAME": "b"}
    params, command = printed(pkm_node, capsys, monkeypatch, env, "controller", "--index", "2")
    assert params["controller_name"] == "turntable_controller" and params["scheme"] == "pidff"
    assert command[:4] == ["pidff_controller", "--ros-args", "-r",
                           "__node:=turntable_controller"]
    monkeypatch.setenv("EXPERIMENT", "planar_p2p_pid")
    assert pkm_node.main(["controller", "--index", "2"]) == 0
    assert "has 1 controller(s), none number 2: nothing to run" in capsys.readouterr().err


def test_a_bad_experiment_is_one_line_and_exit_2(pkm_node, capsys, monkeypatch) -> None:
    monkeypatch.setenv("EXPERIMENT", "nope")
    with pytest.raises(SystemExit) as exit_info:
        pkm_node.main(["plant"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("pkm-node: error: unknown experiment 'nope'") and err.count("\n") == 1
