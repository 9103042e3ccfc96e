"""An experiment's controller ``switches:``: read, refused when malformed, embedded in a bag's
experiment and run by the core loop."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from pkm_ros.bags.contents import embedded_experiment_yaml
from pkm_ros.core.controllers import build_slots
from pkm_ros.core.controllers.switching import STAGE_SIGNAL, SwitchingController
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import SwitchSpec, load_experiment
from pkm_ros.core.robots import load_robot
from pkm_ros.core.simulate import simulate

PD = {"kp": 4000.0, "kd": 6.0}


def write(tmp_path: Path, switches: object, duration_s: float = 0.01) -> Path:
    """A VELOCE experiment file whose PD controller has these ``switches``."""
    data = {"extends": "veloce_p2p_pd", "duration_s": duration_s,
            "controller": {"scheme": "pd", "gains": PD, "switches": switches}}
    path = tmp_path / "switched.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_the_shipped_veloce_experiment_switches_from_pd_to_affpd_bumpless() -> None:
    """veloce_p2p_pd_to_affpd: PD from 0, AFFPD (its gains file resolved) from 0.2 s."""
    experiment = load_experiment("veloce_p2p_pd_to_affpd")
    spec = experiment.controller_specs()[0]
    assert (spec.scheme, len(spec.switches)) == ("pd", 1)
    switch = spec.switches[0]
    assert (switch.at_s, switch.scheme, switch.bumpless, switch.bumpless_tau_s) == (
        0.2, "affpd", True, 0.01)
    assert "adaptation_gain" in switch.gains


def test_switches_are_read_with_their_defaults(tmp_path: Path) -> None:
    """A switch without bumpless keys is a hard one; the spec keeps the inline gains."""
    experiment = load_experiment(write(tmp_path, [{"at_s": 0.005, "scheme": "pd",
                                                   "gains": {"kp": 100.0}}]))
    assert experiment.switches == (SwitchSpec(0.005, "pd", {"kp": 100.0}),)


@pytest.mark.parametrize(("switches", "match"), [
    ({"at_s": 0.005}, r"switches: expected a non-empty list"),
    ([], r"switches: expected a non-empty list"),
    (["pd"], r"switches\[0\]: expected a mapping"),
    ([{"at": 0.005, "scheme": "pd", "gains": PD}], r"switches\[0\]\.at' \(did you mean 'at_s'"),
    ([{"at_s": "soon", "scheme": "pd", "gains": PD}], r"switches\[0\]\.at_s: expected a"),
    ([{"at_s": 0.0, "scheme": "pd", "gains": PD}], r"switches\[0\]\.at_s: .*> 0"),
    ([{"at_s": 0.01, "scheme": "pd", "gains": PD}], r"not before the end of the run"),
    ([{"at_s": 0.004, "scheme": "pd", "gains": PD},
      {"at_s": 0.004, "scheme": "pd", "gains": PD}], r"switches\[1\]\.at_s: .*not after"),
    ([{"at_s": 0.005, "scheme": "nope", "gains": PD}], r"unknown control scheme 'nope'"),
    ([{"at_s": 0.005, "scheme": "pd", "gains": {"kq": 1.0}}],
     r"switches\[0\]\.gains\.kq' \(did you mean 'kp'"),
    ([{"at_s": 0.005, "scheme": "pd", "gains": PD, "bumpless": "yes"}],
     r"bumpless: expected true or false"),
    ([{"at_s": 0.005, "scheme": "pd", "gains": PD, "bumpless_tau_s": -1.0}],
     r"bumpless_tau_s: .*> 0"),
])
def test_a_malformed_switch_is_refused_naming_its_key(tmp_path: Path, switches: object,
                                                     match: str) -> None:
    """Every malformed switch is a one-line ConfigError naming the switch and its key."""
    with pytest.raises(ConfigError, match=match):
        load_experiment(write(tmp_path, switches))


def write_listed(tmp_path: Path, scheme: str, gains: object) -> Path:
    """The two-controller planar experiment whose left controller (d1) switches to
    ``scheme`` at 10 ms."""
    path = tmp_path / "listed.yaml"
    path.write_text(yaml.safe_dump({
        "extends": "planar_open_loop_two_controllers",
        "controllers": [
            {"name": "left", "scheme": "open_loop", "actuators": ["d1"],
             "gains": {"signal": "constant", "offset": 1.0},
             "switches": [{"at_s": 0.01, "scheme": scheme, "gains": gains}]},
            {"name": "right", "scheme": "open_loop", "actuators": ["d3"],
             "gains": {"signal": "constant", "offset": -0.5}}]}))
    return path


def test_a_listed_controller_carries_its_own_switches(tmp_path: Path) -> None:
    """Under ``controllers:`` each entry has its switches; its slot runs them."""
    experiment = load_experiment(write_listed(tmp_path, "open_loop",
                                              {"signal": "constant", "offset": 2.0}))
    assert experiment.controllers[0].switches[0].gains["offset"] == 2.0
    slots = build_slots(experiment.controller_specs(), load_robot(experiment.robot),
                        experiment.period_s)
    assert isinstance(slots[0].controller, SwitchingController)
    assert not isinstance(slots[1].controller, SwitchingController)


def test_a_switch_to_a_whole_robot_law_is_refused_on_a_subset(tmp_path: Path) -> None:
    """A controller owning a subset cannot switch to a law that needs the whole robot."""
    experiment = load_experiment(write_listed(tmp_path, "computed_torque",
                                              "planar2dof_computed_torque"))
    with pytest.raises(ConfigError, match="scheme computed_torque drives every actuator"):
        build_slots(experiment.controller_specs(), load_robot(experiment.robot),
                    experiment.period_s)


@pytest.mark.parametrize("listed", [False, True])
def test_the_embedded_experiment_keeps_the_switches(tmp_path: Path, listed: bool) -> None:
    """A bag's embedded experiment reads back with the same switches (gains inlined), for a
    single controller and for listed ones."""
    experiment = load_experiment(
        write_listed(tmp_path, "open_loop", {"signal": "constant", "offset": 2.0})
        if listed else "veloce_p2p_pd_to_affpd")
    embedded = tmp_path / "embedded.yaml"
    embedded.write_text(embedded_experiment_yaml(experiment))
    switches = [spec.switches for spec in load_experiment(embedded).controller_specs()]
    assert switches == [spec.switches for spec in experiment.controller_specs()]
    assert switches[0]


def test_the_core_loop_records_the_stage_in_force(tmp_path: Path) -> None:
    """The run's controller state holds the stage signal: 0 before the switch's step, 1 from
    it (step 50 at 10 kHz for at_s = 5 ms)."""
    experiment = load_experiment(write(tmp_path, [{"at_s": 0.005, "scheme": "pd",
                                                   "gains": {"kp": 100.0}}]))
    record = simulate(experiment)
    stage = record.controller_state[:, record.controller_state_names.index(STAGE_SIGNAL)]
    assert np.flatnonzero(stage[:-1] == 1)[0] == 50
    assert np.all(stage[:50] == 0)


def test_a_switch_without_a_time_is_a_stage_for_requests(tmp_path: Path) -> None:
    """No at_s: the stage is there for the node's switch requests, never scheduled by
    itself; the embedded experiment keeps it so."""
    experiment = load_experiment(write(tmp_path, [{"scheme": "pd", "gains": {"kp": 100.0}}]))
    assert experiment.switches[0].at_s is None
    slots = build_slots(experiment.controller_specs(), load_robot("veloce"),
                        experiment.period_s)
    assert slots[0].controller.schedule == ()
    embedded = tmp_path / "embedded.yaml"
    embedded.write_text(embedded_experiment_yaml(experiment))
    assert load_experiment(embedded).switches == experiment.switches
