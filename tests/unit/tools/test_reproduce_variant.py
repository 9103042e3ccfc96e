"""How ``pkm reproduce`` builds a sweep's variants of an experiment, and runs each once."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import resolve
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.robots import load_robot, robot_data
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.tools import reproduce
from pkm_ros.tools.reproduce import Ran, _nominal, _sweep, variant
from pkm_ros.tools.reproduce_claims import Claim, same_value

STIFFNESS = "robot.plant.environment.contacts.0.stiffness.value"


def test_waypoint_scale_scales_every_move_from_the_first_waypoint(tmp_path: Path) -> None:
    """Each waypoint's offset from the first is multiplied by the value; the first stays, the
    duration too (the segment times are the experiment's), and its nominal value is 1."""
    base = load_experiment("veloce_p2p_pd")
    scaled = variant(base, "waypoint_scale", 0.5, tmp_path)
    first = base.trajectory["waypoints"][0]
    for ours, theirs in zip(scaled.trajectory["waypoints"], base.trajectory["waypoints"]):
        assert_allclose(ours, [a + 0.5 * (b - a) for a, b in zip(first, theirs)], rtol=0,
                        atol=1e-15)
    assert scaled.duration_s == base.duration_s and _nominal(base, "waypoint_scale") == 1.0


def test_a_robot_value_inside_a_list_is_changed_alone(tmp_path: Path) -> None:
    """``robot.plant.environment.contacts.0.stiffness.value`` writes a robot that differs from
    the experiment's in that one number, and the nominal is read from the robot as a float
    (PyYAML reads the YAML's 1.0e5 as a string)."""
    base = load_experiment("h4_ellipse_impedance")
    stiff = variant(base, STIFFNESS, 5.0e5, tmp_path)
    assert _nominal(base, STIFFNESS) == 1.0e5 and _nominal(stiff, STIFFNESS) == 5.0e5
    ours, theirs = robot_data(Path(stiff.robot)), robot_data(resolve("robots", base.robot))
    ours_contact = ours["plant"]["environment"]["contacts"][0]
    theirs_contact = theirs["plant"]["environment"]["contacts"][0]
    assert {k: v for k, v in ours_contact.items() if k != "stiffness"} == \
        {k: v for k, v in theirs_contact.items() if k != "stiffness"}
    assert ours_contact["stiffness"]["source"] == theirs_contact["stiffness"]["source"]
    load_robot(stiff.robot)


def test_a_slower_feed_lengthens_the_run_by_the_extra_motion_time(tmp_path: Path) -> None:
    """Half the feed override keeps the nominal rest after the motion: the run lasts longer by
    exactly the extra motion time, and the default (absent key) is the nominal 1."""
    base = load_experiment("arrow_pyramid_pidff_pass")
    slow = variant(base, "trajectory.feed_override", 0.5, tmp_path)
    robot = load_robot(base.robot)
    extra_s = (build_trajectory(slow.trajectory, robot).duration_s -
               build_trajectory(base.trajectory, robot).duration_s)
    assert extra_s > 1.0
    assert slow.duration_s == pytest.approx(base.duration_s + extra_s, rel=1e-12)
    assert _nominal(base, "trajectory.feed_override") == 1.0


@pytest.mark.parametrize(("parameter", "message"), [
    ("waypoints_scale", "unknown sweep parameter 'waypoints_scale'"),
    ("robot.plant.environment.contacts.3.stiffness.value", "no '3' in the robot"),
])
def test_a_bad_sweep_parameter_is_refused_by_name(tmp_path: Path, parameter: str,
                                                  message: str) -> None:
    """A parameter the sweeps do not know, or a robot path that is not there, is one error
    naming it."""
    with pytest.raises(ConfigError, match=message):
        variant(load_experiment("h4_ellipse_impedance"), parameter, 1.0, tmp_path)


def test_same_value_allows_the_digits_yaml_and_the_loaders_differ_in() -> None:
    """Swept values equal to a nominal within 1e-3 per number are the nominal run."""
    assert same_value(0.0273273, 0.02732733) and same_value([7.584, 8.54], [7.5840001, 8.54])
    assert not same_value(0.5, 1.0) and not same_value([7.584], [7.584, 8.54])


def test_claims_sharing_a_sweep_run_each_variant_once(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    """Two claims sweeping the same experiment and values start one run per value off the
    nominal (the nominal reuses the claim's own run)."""
    started: list[str] = []

    def fake_run(experiment: Any, reporter: Any, what: str) -> Ran:
        started.append(experiment.name)
        return Ran(experiment, {"endpoint_error_um": {"x": 1.0}}, None, False)  # type: ignore[arg-type]

    monkeypatch.setattr(reproduce, "_run", fake_run)
    base = load_experiment("planar_p2p_computed_torque")
    ran = {base.name: Ran(base, {"endpoint_error_um": {"x": 2.0}}, None, False)}  # type: ignore[arg-type]
    nominal = _nominal(base, "move_polar")
    sweep = {"parameter": "move_polar", "label": "move", "values": [[2.0, 8.54], nominal]}
    cache: dict[Any, Any] = {}
    for claim_id in ("a", "b"):
        claim = Claim(id=claim_id, seed="001", text="t", kind="below", metric="endpoint_error_um.*",
                      experiment=base.name, limit=10.0, sweep=sweep)
        result = _sweep(claim, ran, False, tmp_path, reproduce.Reporter(0), tmp_path, cache)
        assert result is not None
        assert [p["figure"] for p in result["points"]] == [1.0, 2.0]
    assert started == [f"{base.name}@[2.0,8.54]"]
