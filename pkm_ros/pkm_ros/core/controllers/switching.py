"""A controller that hands over to other control schemes at given sim times (issue 16).

Not a scheme of its own (it has no gains): the stages of one controller slot, each a
scheme's Controller, the first in force from t = 0 and stage i from the step nearest its
switch time t_i (k_i = round(t_i / Ts), so the switch falls on the same step in every layout
and in the core loop). A later stage starts from its own initial state one step before its
switch, in the shadow (updated, its command unused), so that at the switch its rate estimates
have a previous sample to difference (a law started cold at the switch sees e_dot = 0, and its
next command jumps by K_d e_dot); otherwise only the stage in force is updated.

Hard switch: u_k = u_in(t_k) from the switch step on.

Bumpless switch (``bumpless``): at the switch step both laws are evaluated and their
difference is carried as an output offset that decays with time constant tau:

    delta = u_out(t_s) - u_in(t_s)
    u_k = u_in(t_k) + delta exp(-(t_k - t_s) / tau),      t_k >= t_s

so the command at the switch step is exactly the outgoing law's (the switch adds no jump to
what the outgoing controller would have commanded), and each later step the fading offset
adds at most |delta| (1 - exp(-Ts / tau)) <= |delta| Ts / tau to the incoming law's own change.
The offset is the incoming controller's extra state, initialised from the outgoing one's
output (the offset form of bumpless transfer, which needs nothing of either law's internals).
Neither law's output limits apply to the offset: the drive saturates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.types import Measurement, Reference

STAGE_SIGNAL = "switch/stage"


@dataclass(frozen=True)
class Stage:
    """A stage of a switching controller.

    Attributes:
        controller: The law in force from the switch on.
        at_s: Switch time t_i [s] (the first stage: 0).
        bumpless: Carry the outgoing command over as a decaying offset.
        bumpless_tau_s: The offset's time constant tau [s].
    """

    controller: Controller
    at_s: float = 0.0
    bumpless: bool = False
    bumpless_tau_s: float = 0.01


class SwitchingController:
    """The stages of one controller slot, switched at their steps; the same interface as a
    Controller (``update``, ``reset``, the internal state) for the slot, the core loop and
    the controller node.

    Internal state: ``switch/stage`` (the index of the stage in force, recorded every step,
    so the bag holds each switch and its stamp), then every stage's own signals prefixed with
    ``stageI_SCHEME/`` (a stage not in force keeps its last values).

    Raises:
        ConfigError: No stages, a stage period unlike the first's, a switch that is not on a
            later step than the previous one, or a non-positive bumpless time constant.
    """

    def __init__(self, stages: list[Stage]) -> None:
        if not stages:
            raise ConfigError("a switching controller needs at least one stage")
        self.stages = tuple(stages)
        first = stages[0].controller
        self.period_s = first.period_s
        self.scheme = "+".join(stage.controller.scheme for stage in stages)
        self.uses_task_reference = any(s.controller.uses_task_reference for s in stages)
        self.uses_wrench = any(s.controller.uses_wrench for s in stages)
        self._switch_steps = []
        previous = 0
        for i, stage in enumerate(stages[1:], start=1):
            if stage.controller.period_s != self.period_s:
                raise ConfigError(f"switch {i}: its period differs from the first stage's")
            if not math.isfinite(stage.at_s):
                raise ConfigError(f"switch {i}: at_s {stage.at_s} s is not a finite time")
            step = round(stage.at_s / self.period_s)
            if step <= previous:
                raise ConfigError(f"switch {i}: at_s {stage.at_s} s falls on step {step}, not "
                                  f"after the previous switch's step {previous}")
            if stage.bumpless and not stage.bumpless_tau_s > 0.0:
                raise ConfigError(f"switch {i}: bumpless_tau_s must be > 0 s, got "
                                  f"{stage.bumpless_tau_s}")
            self._switch_steps.append(step)
            previous = step
        n = first.robot.n_actuators
        self._offset = np.zeros(n)
        self._u = np.zeros(n)
        self._decay = 1.0
        self._names = (STAGE_SIGNAL, *(
            f"stage{i}_{stage.controller.scheme}/{name}" for i, stage in enumerate(stages)
            for name in stage.controller.internal_state_names()))
        self._state = np.zeros(len(self._names))
        self.reset()

    @property
    def active(self) -> int:
        """Index of the stage in force."""
        return self._active

    def reset(self) -> None:
        """Back to the first stage, every stage's state forgotten, no offset."""
        for stage in self.stages:
            stage.controller.reset()
        self._active = 0
        self._offset[:] = 0.0
        self._decay = 1.0

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """The command at ``t`` [s] of the stage in force, switching first if ``t`` is on or
        past the next switch's step (the step before, the next stage runs in the shadow)."""
        nxt = self._active + 1
        if nxt < len(self.stages):
            steps_to_switch = self._switch_steps[nxt - 1] - round(t / self.period_s)
            if steps_to_switch == 1:
                self.stages[nxt].controller.update(t, measurement, reference)
            elif steps_to_switch <= 0:
                return self._switch(t, measurement, reference, nxt)
        u_in = self.stages[self._active].controller.update(t, measurement, reference)
        np.add(u_in, self._offset, out=self._u)
        self._offset *= self._decay
        return self._u

    def _switch(self, t: float, measurement: Measurement, reference: Reference,
                nxt: int) -> np.ndarray:
        outgoing, incoming = self.stages[self._active], self.stages[nxt]
        self._active = nxt
        u_in = incoming.controller.update(t, measurement, reference)
        if not incoming.bumpless:
            self._offset[:] = 0.0
            self._decay = 1.0
            self._u[:] = u_in
            return self._u
        u_out = outgoing.controller.update(t, measurement, reference)
        np.subtract(u_out, u_in, out=self._offset)
        self._decay = math.exp(-self.period_s / incoming.bumpless_tau_s)
        self._offset *= self._decay
        self._u[:] = u_out  # exactly: u_in + (u_out - u_in) may differ in the last bit
        return self._u

    def internal_state_names(self) -> tuple[str, ...]:
        """``switch/stage`` and every stage's signals (see the class docstring)."""
        return self._names

    def internal_state(self) -> np.ndarray:
        """The stage in force and every stage's signals after the last update."""
        self._state[0] = self._active
        i = 1
        for stage in self.stages:
            values = stage.controller.internal_state()
            self._state[i:i + values.size] = values
            i += values.size
        return self._state
