"""Switching between control schemes at a stamp: hard and bumpless hand-overs checked
against a hand calculation, the shadow step, the stage signal and the refused schedules."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.config import load_yaml, resolve
from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.switching import (
    STAGE_SIGNAL,
    Stage,
    SwitchingController,
    SwitchRefusedError,
)
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots import load_robot
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("veloce")
TS = 1e-4
Q_D = np.array([0.2, 0.1, 0.25, 0.05])


def p_law(kp: float, kd: float = 0.0):
    """A VELOCE joint PD (seed 004 eq 5) with these gains, unlimited."""
    return build_controller("pd", ROBOT, {"kp": kp, "kd": kd}, TS)


def errors(steps: int) -> np.ndarray:
    """A joint error e_k that changes every step (rows k), so that each law's command does."""
    k = np.arange(steps)[:, None]
    return 1e-3 * np.array([1.0, -2.0, 0.5, 0.25]) * (1.0 + 0.1 * k + 0.01 * k**2)


def run(controller, steps: int, velocity: bool = True) -> tuple[np.ndarray, list[float]]:
    """Commands and stage signals of ``steps`` updates at t = k Ts on the errors of `errors`
    (a drive velocity equal to the reference's, so e_dot = 0, unless ``velocity`` is False)."""
    commands, stages = [], []
    for k, e in enumerate(errors(steps)):
        measurement = Measurement(position=Q_D - e,
                                  velocity=np.zeros(4) if velocity else None)
        reference = Reference(position=Q_D.copy(), velocity=np.zeros(4),
                              acceleration=np.zeros(4))
        commands.append(controller.update(k * TS, measurement, reference).copy())
        stages.append(controller.internal_state()[0])
    return np.array(commands), stages


def test_a_hard_switch_hands_over_on_its_step() -> None:
    """Kp 100 until step 3, Kp 300 from step 3 (at_s = 3 Ts): u_k = Kp e_k of the stage in
    force, and the stage signal says which, step by step."""
    switching = SwitchingController([Stage(p_law(100.0)), Stage(p_law(300.0), 3 * TS)])
    u, stages = run(switching, 6)
    e = errors(6)
    assert_allclose(u[:3], 100.0 * e[:3], rtol=1e-12)
    assert_allclose(u[3:], 300.0 * e[3:], rtol=1e-12)
    assert stages == [0, 0, 0, 1, 1, 1]


@pytest.mark.parametrize(("at_steps", "step"), [(2.4, 2), (2.6, 3), (3.0, 3)])
def test_the_switch_falls_on_the_step_nearest_its_time(at_steps: float, step: int) -> None:
    """at_s = 2.4 Ts switches on step 2, 2.6 Ts and 3 Ts on step 3."""
    switching = SwitchingController([Stage(p_law(1.0)), Stage(p_law(2.0), at_steps * TS)])
    _, stages = run(switching, 5)
    assert stages.index(1) == step


def test_a_bumpless_switch_carries_the_outgoing_command_as_a_decaying_offset() -> None:
    """At the switch step s the command is the outgoing law's, 100 e_s; after it
    u_k = 300 e_k + (100 e_s - 300 e_s) exp(-(k - s) Ts / tau)."""
    tau = 3 * TS
    switching = SwitchingController([Stage(p_law(100.0)),
                                     Stage(p_law(300.0), 4 * TS, True, tau)])
    u, _ = run(switching, 12)
    e = errors(12)
    delta = 100.0 * e[4] - 300.0 * e[4]
    expected = [300.0 * e[k] + delta * math.exp(-(k - 4) * TS / tau) for k in range(4, 12)]
    assert_allclose(u[4], 100.0 * e[4], rtol=1e-12)
    assert_allclose(u[4:], expected, rtol=1e-12)


def test_the_bumpless_bound_holds_step_by_step() -> None:
    """The stated bound: the switch adds nothing to the outgoing law's own change at the
    switch step, and each later step the fade adds at most |delta| Ts / tau to the incoming
    law's own change."""
    tau = 5 * TS
    switching = SwitchingController([Stage(p_law(100.0)),
                                     Stage(p_law(300.0), 4 * TS, True, tau)])
    u, _ = run(switching, 20)
    e = errors(20)
    assert_allclose(u[4] - u[3], 100.0 * (e[4] - e[3]), rtol=1e-10)
    delta = np.abs(200.0 * e[4])
    own = 300.0 * np.diff(e[4:], axis=0)
    added = np.abs(np.diff(u[4:], axis=0) - own)
    assert np.all(added <= delta * TS / tau * (1 + 1e-9))


def test_the_incoming_law_runs_in_the_shadow_the_step_before_its_switch() -> None:
    """With positions only, the incoming PD's first command in force differences against the
    step before (u_s = Kp e_s + Kd (e_s - e_{s-1}) / Ts), not e_dot = 0 of a cold start."""
    switching = SwitchingController([Stage(p_law(100.0)), Stage(p_law(300.0, 2.0), 3 * TS)])
    u, _ = run(switching, 5, velocity=False)
    e = errors(5)
    assert_allclose(u[3], 300.0 * e[3] + 2.0 * (e[3] - e[2]) / TS, rtol=1e-10)


def test_reset_goes_back_to_the_first_stage_without_offset() -> None:
    """After reset the same inputs give the same commands as the first time."""
    switching = SwitchingController([Stage(p_law(100.0)),
                                     Stage(p_law(300.0), 2 * TS, True, TS)])
    first, _ = run(switching, 6)
    switching.reset()
    assert switching.active == 0
    again, _ = run(switching, 6)
    assert_allclose(again, first, rtol=0, atol=0)


def test_the_internal_state_names_every_stage() -> None:
    """The stage signal first, then each stage's own signals under ``stageI_SCHEME/``."""
    gains = load_yaml(resolve("controllers", "veloce_affpd"))["gains"]
    affpd = build_controller("affpd", ROBOT, gains, TS)
    switching = SwitchingController([Stage(p_law(100.0)), Stage(affpd, 2 * TS)])
    names = switching.internal_state_names()
    assert names[0] == STAGE_SIGNAL
    assert names[1:] == tuple(f"stage1_affpd/{n}" for n in affpd.internal_state_names())
    assert switching.internal_state().shape == (len(names),)


@pytest.mark.parametrize(("stages", "match"), [
    ([], "at least one stage"),
    ([Stage(p_law(1.0)), Stage(p_law(2.0), 0.3 * TS)], "falls on step 0"),
    ([Stage(p_law(1.0)), Stage(p_law(2.0), 2 * TS), Stage(p_law(3.0), 2.2 * TS)],
     "not 2 or more after the previous switch.s step 2"),
    ([Stage(p_law(1.0)), Stage(p_law(2.0), float("nan"))], "at_s nan s is not a finite time"),
    ([Stage(p_law(1.0)), Stage(p_law(2.0), 2 * TS, True, 0.0)], "bumpless_tau_s must be > 0"),
    ([Stage(p_law(1.0)), Stage(build_controller("pd", ROBOT, {"kp": 1.0}, 2 * TS), 4 * TS)],
     "period differs"),
])
def test_a_schedule_that_cannot_run_is_refused(stages: list[Stage], match: str) -> None:
    """No stage, a switch before the first step or on the previous one's, a NaN time, a
    non-positive time constant, or a stage at another rate: a clear ConfigError."""
    with pytest.raises(ConfigError, match=match):
        SwitchingController(stages)


def on_request() -> SwitchingController:
    """Kp 100 in force; stage 1 (Kp 300) only on request; stage 2 (Kp 50) at 8 Ts."""
    return SwitchingController([Stage(p_law(100.0)), Stage(p_law(300.0), None),
                                Stage(p_law(50.0), 8 * TS)])


def test_a_stage_without_a_time_runs_only_on_request() -> None:
    """Unrequested, the on-request stage never comes; requested for 3 Ts it is in force from
    step 3 to the timed switch at step 8, with that stage's commands."""
    _, stages = run(on_request(), 10)
    assert stages == [0] * 8 + [2, 2]
    switching = on_request()
    assert switching.request(1, 3 * TS) == 3
    u, stages = run(switching, 10)
    assert stages == [0, 0, 0, 1, 1, 1, 1, 1, 2, 2]
    assert_allclose(u[3:8], 300.0 * errors(10)[3:8], rtol=1e-12)


def test_a_repeated_request_is_the_same_switch() -> None:
    """Asking again for a switch already scheduled (a replay repeating the run's) returns its
    step and schedules nothing more; the timed switch itself may be asked for too."""
    switching = on_request()
    assert switching.request(1, 3 * TS) == 3
    assert switching.request(1, 3.2 * TS) == 3
    assert switching.request(2, 8 * TS) == 8
    assert switching.schedule == ((3, 1), (8, 2))


@pytest.mark.parametrize(("stage", "at_steps", "match"), [
    (1, 1.0, "too late, the step before it has been computed"),
    (1, 7.0, "within a step of the switch to stage 2"),
    (0, 5.0, "already in force then"),
    (2, 5.0, "is the next switch's"),
    (3, 5.0, "the stages are 0-2"),
    (1, float("inf"), "not a finite time"),
])
def test_a_request_that_cannot_be_honoured_is_refused(stage: int, at_steps: float,
                                                      match: str) -> None:
    """After steps 0 and 1: too late for step 1 (its shadow step 0 is past), next to another
    switch, to the stage in force or to the next switch's, to no stage, at no finite time."""
    switching = on_request()
    run(switching, 2)
    with pytest.raises(SwitchRefusedError, match=match):
        switching.request(stage, at_steps * TS)
    assert switching.schedule == ((8, 2),)


def test_a_request_names_a_stage_by_index_or_unique_scheme() -> None:
    """"1" is stage 1; "pd" is ambiguous here (three PD stages), "pid" is no stage."""
    switching = on_request()
    assert switching.stage_index("1") == 1
    with pytest.raises(SwitchRefusedError, match="several stages have that scheme"):
        switching.stage_index("pd")
    with pytest.raises(SwitchRefusedError,
                       match=r"no such stage; the stages are 0 \(pd\), 1 \(pd\)"):
        switching.stage_index("pid")


def test_reset_forgets_the_requests() -> None:
    """After reset only the stages' own switch times remain."""
    switching = on_request()
    switching.request(1, 3 * TS)
    switching.reset()
    assert switching.schedule == ((8, 2),)
