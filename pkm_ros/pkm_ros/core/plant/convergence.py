"""Convergence study of the plant's integrator: the same open-loop run at several substeps,
against a 1 us-substep run of the same ODE (same Baumgarte gains).

    .venv/bin/python -m pkm_ros.core.plant.convergence      # prints the table

Used by tests/unit/core/plant/test_closed_chain.py and quoted in the README.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.plant.closed_chain_plant import ClosedChainPlant
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.base import Robot

REFERENCE_SUBSTEP_S = 1e-6
SUBSTEPS_S = (1e-4, 5e-5, 2.5e-5)


@dataclass(frozen=True)
class OpenLoopCase:
    """An open-loop run: start pose, held command, control period and number of periods.

    Attributes:
        start: Robot -> start task pose.
        command: (robot, start pose) -> command held over the whole run.
        period_s: Control period [s].
        steps: Control periods run.
    """

    start: Callable[[Robot], np.ndarray]
    command: Callable[[Robot, np.ndarray], np.ndarray]
    period_s: float
    steps: int


CASES = {
    # (1.0, -0.5) N from rest at mid-stroke, 50 ms at 2 kHz (planar_open_loop_force)
    "planar2dof": OpenLoopCase(lambda r: r.fk(np.array([0.0795, 0.1395])),
                               lambda r, X: np.array([1.0, -0.5]), 5e-4, 100),
    # unequal voltages [V] from home, 20 ms at 10 kHz
    "stewart": OpenLoopCase(lambda r: np.zeros(6),
                            lambda r, X: np.array([2.0, -1.0, 1.5, -2.0, 1.0, 0.5]), 1e-4, 200),
    # gravity torques plus a push [N*m] from home, 20 ms at 10 kHz
    "veloce": OpenLoopCase(lambda r: r.home_pose,
                           lambda r, X: r.gravity(r.ik(X)) + np.array([1.0, -0.5, 0.3, 0.8]),
                           1e-4, 200),
}


def plant_with_substep(name: str, substep_s: float) -> tuple[Robot, ClosedChainPlant]:
    """The robot's plant with another max_substep_s (the same Baumgarte gains: the same
    ODE)."""
    robot = load_robot(name)
    robot.plant_section = copy.deepcopy(robot.plant_section)
    robot.plant_section.setdefault("integrator", {})["max_substep_s"] = substep_s
    return robot, build_plant(robot)


def open_loop_positions(name: str, substep_s: float) -> tuple[np.ndarray, float]:
    """Exact actuator positions after the case's run at ``substep_s``, and the plant's cost
    per control period [us]."""
    case = CASES[name]
    robot, plant = plant_with_substep(name, substep_s)
    X0 = case.start(robot)
    plant.reset(X0)
    u = case.command(robot, X0)
    start = time.perf_counter()
    for _ in range(case.steps):
        plant.step(u, case.period_s)
    cost_us = (time.perf_counter() - start) / case.steps * 1e6
    return plant.truth().actuator_position, cost_us


def errors(name: str, substeps_s: tuple[float, ...] = SUBSTEPS_S) -> list[float]:
    """Largest actuator-position error against the 1 us run at each substep."""
    reference = open_loop_positions(name, REFERENCE_SUBSTEP_S)[0]
    return [float(np.max(np.abs(open_loop_positions(name, h)[0] - reference)))
            for h in substeps_s]


def main() -> None:
    """Print, per robot, the error at each substep, the ratio per halving and the cost."""
    print(f"{'robot':<12}{'substep [us]':>13}{'error':>12}{'ratio':>8}{'cost [us/period]':>18}")
    for name in CASES:
        reference = open_loop_positions(name, REFERENCE_SUBSTEP_S)[0]
        previous = None
        for h in SUBSTEPS_S:
            positions, cost = open_loop_positions(name, h)
            error = float(np.max(np.abs(positions - reference)))
            ratio = f"{previous / error:8.2f}" if previous else " " * 8
            print(f"{name:<12}{h * 1e6:>13.1f}{error:>12.3e}{ratio}{cost:>18.1f}")
            previous = error


if __name__ == "__main__":
    main()
