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
        controller: The law in force from its switch on.
        at_s: Switch time t_i [s] (the first stage: 0); None: only on request (`request`).
        bumpless: Carry the outgoing command over as a decaying offset.
        bumpless_tau_s: The offset's time constant tau [s].
    """

    controller: Controller
    at_s: float | None = 0.0
    bumpless: bool = False
    bumpless_tau_s: float = 0.01


class SwitchRefusedError(ConfigError):
    """A switch request that cannot be honoured (unknown stage, a stamp already passed)."""


class SwitchingController:
    """The stages of one controller slot, switched at their steps; the same interface as a
    Controller (``update``, ``reset``, the internal state) for the slot, the core loop and
    the controller node.

    The schedule holds the stages' own switch times and the requests (`request`); each entry
    switches to its stage on its step. A stage switched to starts from its initial state
    (reset) one step before, in the shadow; switching to the stage in force restarts it so.

    Internal state: ``switch/stage`` (the index of the stage in force, recorded every step,
    so the bag holds each switch and its stamp), then every stage's own signals prefixed with
    ``stageI_SCHEME/`` (a stage not in force keeps its last values).

    Raises:
        ConfigError: No stages, a stage period unlike the first's, a timed switch that is not
            on a later step than the previous timed one, or a non-positive time constant.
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
        self._timed: list[tuple[int, int]] = []  # (step, stage) from the stages' at_s
        previous = 0
        for i, stage in enumerate(stages[1:], start=1):
            if stage.controller.period_s != self.period_s:
                raise ConfigError(f"switch {i}: its period differs from the first stage's")
            if stage.bumpless and not stage.bumpless_tau_s > 0.0:
                raise ConfigError(f"switch {i}: bumpless_tau_s must be > 0 s, got "
                                  f"{stage.bumpless_tau_s}")
            if stage.at_s is None:
                continue
            if not math.isfinite(stage.at_s):
                raise ConfigError(f"switch {i}: at_s {stage.at_s} s is not a finite time")
            step = round(stage.at_s / self.period_s)
            if step <= previous + (1 if self._timed else 0):
                raise ConfigError(f"switch {i}: at_s {stage.at_s} s falls on step {step}, not "
                                  f"2 or more after the previous switch's step {previous} (the "
                                  "step before a switch is its stage's shadow step)")
            self._timed.append((step, i))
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

    @property
    def schedule(self) -> tuple[tuple[int, int], ...]:
        """The switches still to come: (step, stage), in step order."""
        return tuple(self._schedule)

    def reset(self) -> None:
        """Back to the first stage and the stages' own schedule (requests forgotten), every
        stage's state forgotten, no offset."""
        for stage in self.stages:
            stage.controller.reset()
        self._active = 0
        self._schedule = list(self._timed)
        self._last_step = -1
        self._offset[:] = 0.0
        self._decay = 1.0

    def stage_index(self, name: str) -> int:
        """The stage a request names: its index (``"1"``) or its scheme when no other stage
        has it.

        Raises:
            SwitchRefusedError: No such stage, or a scheme several stages have.
        """
        if name.isdigit() and int(name) < len(self.stages):
            return int(name)
        matches = [i for i, stage in enumerate(self.stages) if stage.controller.scheme == name]
        if len(matches) == 1:
            return matches[0]
        known = ", ".join(f"{i} ({stage.controller.scheme})" for i, stage in
                          enumerate(self.stages))
        why = "several stages have that scheme" if matches else "no such stage"
        raise SwitchRefusedError(f"switch to {name!r}: {why}; the stages are {known}")

    def request(self, stage: int, t_s: float) -> int:
        """Switch to ``stage`` on the step nearest ``t_s`` [s]; the step. A request for a
        switch already scheduled there is that switch (so a replay may repeat them).

        Raises:
            SwitchRefusedError: An unknown stage, a non-finite time, or a step whose shadow step
                (the one before) has been computed already.
        """
        if not 0 <= stage < len(self.stages):
            raise SwitchRefusedError(f"switch to stage {stage}: the stages are 0-"
                                f"{len(self.stages) - 1}")
        if not math.isfinite(t_s):
            raise SwitchRefusedError(f"switch to stage {stage}: t = {t_s} s is not a finite time")
        step = round(t_s / self.period_s)
        if (step, stage) in self._schedule:
            return step
        where = f"switch to stage {stage} at t = {t_s:.6f} s"
        if step - 1 <= self._last_step:
            raise SwitchRefusedError(
                f"{where}: too late, the step before it has been computed (the controller is "
                f"at t = {self._last_step * self.period_s:.6f} s)")
        near = [s for s in self._schedule if abs(s[0] - step) <= 1]
        if near:
            raise SwitchRefusedError(f"{where}: within a step of the switch to stage {near[0][1]} "
                                f"at t = {near[0][0] * self.period_s:.6f} s")
        before = [s for s in self._schedule if s[0] < step]
        after = [s for s in self._schedule if s[0] > step]
        if (before[-1][1] if before else self._active) == stage or \
                (after and after[0][1] == stage):
            raise SwitchRefusedError(f"{where}: that stage is already in force then, or is the "
                                "next switch's (a stage cannot hand over to itself)")
        self._schedule.append((step, stage))
        self._schedule.sort()
        return step

    def update(self, t: float, measurement: Measurement, reference: Reference) -> np.ndarray:
        """The command at ``t`` [s] of the stage in force, switching first if ``t`` is on or
        past the next switch's step (the step before, the next stage runs in the shadow)."""
        step = round(t / self.period_s)
        self._last_step = step
        if self._schedule:
            steps_to_switch = self._schedule[0][0] - step
            if steps_to_switch == 1:
                incoming = self.stages[self._schedule[0][1]].controller
                incoming.reset()
                incoming.update(t, measurement, reference)
            elif steps_to_switch <= 0:
                return self._switch(t, measurement, reference, self._schedule.pop(0)[1])
        u_in = self.stages[self._active].controller.update(t, measurement, reference)
        np.add(u_in, self._offset, out=self._u)
        self._offset *= self._decay
        return self._u

    def _switch(self, t: float, measurement: Measurement, reference: Reference,
                nxt: int) -> np.ndarray:
        outgoing, incoming = self.stages[self._active], self.stages[nxt]
        u_out = np.array(outgoing.controller.update(t, measurement, reference)) \
            if incoming.bumpless else None
        self._active = nxt
        u_in = incoming.controller.update(t, measurement, reference)
        if u_out is None:
            self._offset[:] = 0.0
            self._decay = 1.0
            self._u[:] = u_in
            return self._u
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
