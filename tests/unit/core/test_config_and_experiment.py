"""Config lookup, YAML errors and experiment loading."""

from __future__ import annotations

from pathlib import Path

import pytest

from pkm_ros.core.config import load_yaml, number, resolve
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import load_experiment


def test_unknown_names_list_the_known_ones() -> None:
    """An unknown robot name is refused with the list of known robots."""
    with pytest.raises(ConfigError, match=r"unknown robot 'nope' \(known: .*planar2dof"):
        resolve("robots", "nope")


def test_missing_file_path_is_refused() -> None:
    """A YAML path that does not exist is refused naming the path."""
    with pytest.raises(ConfigError, match=r"experiment file not found: /no/such\.yaml"):
        resolve("experiments", "/no/such.yaml")


def test_malformed_yaml_names_the_line(tmp_path: Path) -> None:
    """A YAML syntax error is reported with its file and line, in one line."""
    path = tmp_path / "bad.yaml"
    path.write_text("robot: planar2dof\ncontroller: [unclosed\n")
    with pytest.raises(ConfigError, match=r"malformed YAML in .*bad.yaml line \d"):
        load_yaml(path)


def test_unsigned_exponents_are_numbers() -> None:
    """PyYAML reads 1.0e8 as a string; number() still accepts it."""
    assert number({"k": "1.0e8"}, "k", "here") == 1e8
    with pytest.raises(ConfigError, match=r"here\.k: expected a number"):
        number({"k": "fast"}, "k", "here")


def test_demo_experiment_loads_with_exact_integer_period() -> None:
    """The demo runs 400 steps of exactly 500000 ns."""
    experiment = load_experiment("planar_p2p_computed_torque")
    assert (experiment.period_ns, experiment.n_steps) == (500_000, 400)
    assert experiment.gains["natural_frequency_rad_s"] > 0


def test_incomplete_experiment_names_the_missing_field(write_experiment) -> None:
    """An experiment without a controller section is refused naming it."""
    path = write_experiment("planar_p2p_computed_torque", controller=None)
    with pytest.raises(ConfigError, match=r"\.controller: missing"):
        load_experiment(path)


def test_gains_file_of_another_scheme_is_refused(write_experiment) -> None:
    """Pointing a pid experiment at computed-torque gains is refused."""
    path = write_experiment("planar_p2p_computed_torque",
                            controller={"scheme": "pid", "gains": "planar2dof_computed_torque"})
    with pytest.raises(ConfigError, match="is for scheme 'computed_torque', not 'pid'"):
        load_experiment(path)


def test_negative_rate_override_is_refused() -> None:
    """A rate override of 0 is refused naming the field, in words a caller can rename."""
    with pytest.raises(ConfigError, match="rate_hz: must be > 0") as raised:
        load_experiment("planar_p2p_computed_torque").with_overrides(rate_hz=0.0)
    assert str(raised.value.named("--rate")) == "--rate: must be > 0, got 0.0"


def test_extending_experiment_overrides_only_what_it_sets(tmp_path: Path) -> None:
    """A variant with ``extends`` keeps the base's trajectory and rate, replaces the gains it
    names, merges mappings key by key and is named by its own file."""
    variant = tmp_path / "variant.yaml"
    variant.write_text("extends: veloce_p2p_affpd\ncontroller:\n  gains: veloce_affpd_separated\n"
                       "paper:\n  inherit: true\n  source: mine\n")
    base = load_experiment("veloce_p2p_affpd")
    experiment = load_experiment(variant)
    assert experiment.name == "variant"
    assert (experiment.robot, experiment.scheme) == (base.robot, base.scheme)
    assert experiment.trajectory == base.trajectory and experiment.rate_hz == base.rate_hz
    assert experiment.gains["adaptation_filter_hz"] == 20.0
    assert experiment.paper["source"] == "mine"
    assert experiment.paper["rmse_t_cm"] == base.paper["rmse_t_cm"]


def test_a_variant_does_not_inherit_the_papers_figures_unless_it_says_so(
        tmp_path: Path) -> None:
    """A variant with other waypoints has no paper figures; `paper: inherit` takes them."""
    variant = tmp_path / "other_moves.yaml"
    variant.write_text("extends: veloce_p2p_pd\ntrajectory:\n  segment_duration_s: 0.4\n")
    assert load_experiment(variant).paper == {}
    variant.write_text("extends: veloce_p2p_pd\npaper: inherit\n")
    assert load_experiment(variant).paper == load_experiment("veloce_p2p_pd").paper


def test_extends_cycles_and_bad_values_are_refused(tmp_path: Path) -> None:
    """An experiment that extends itself through another, or names no experiment, is a clear
    config error."""
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text(f"extends: {b}\n")
    b.write_text(f"extends: {a}\n")
    with pytest.raises(ConfigError, match="extends itself"):
        load_experiment(a)
    a.write_text("extends: [1, 2]\n")
    with pytest.raises(ConfigError, match=r"a\.extends: expected an experiment name"):
        load_experiment(a)
    a.write_text("extends: no_such_experiment\n")
    with pytest.raises(ConfigError, match="no_such_experiment"):
        load_experiment(a)


EXPERIMENTS = Path(__file__).resolve().parents[3] / "config" / "experiments"


@pytest.mark.parametrize("name", sorted(p.stem for p in EXPERIMENTS.glob("*.yaml")))
def test_every_shipped_experiment_builds_its_run(name: str) -> None:
    """Every config/experiments file loads and builds its robot, plant, controller and
    trajectory (variants no other test runs included)."""
    from pkm_ros.core.simulate import build_run

    experiment = load_experiment(name)
    run = build_run(experiment)
    assert experiment.name == name
    assert run.controller.scheme.split("+")[0] == experiment.scheme  # "pd+affpd": switched


def test_a_robot_yaml_extends_another_and_overrides_what_it_sets() -> None:
    """veloce_x4_encoder is veloce.yaml with another encoder resolution: the rest (geometry,
    actuators) is the base's."""
    from pkm_ros.core.robots import load_robot

    base, variant = load_robot("veloce"), load_robot("veloce_x4_encoder")
    assert variant.name == "veloce_x4_encoder" and variant.params == base.params
    assert variant.plant_section["actuators"] == base.plant_section["actuators"]
    assert variant.plant_section["sensors"]["encoder"]["resolution"]["value"] == \
        pytest.approx(2 * 3.141592653589793 / 20000, rel=1e-12)
