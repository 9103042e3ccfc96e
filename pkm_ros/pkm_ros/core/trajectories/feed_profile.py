"""Constant-feed time scaling s(t) with constant-jerk speed changes (seed 002 eq 51-54).

The path length s [m] runs through feed blocks, each a stretch of path with one feed V_i
[m/s]. Every change of speed (0 -> V_1 at the start, V_i -> V_i+1 between blocks,
V_n -> 0 at the end) is the seed's acceleration profile, mirrored for a deceleration:

    jerk  = +J, 0, -J  on (0, t1), (t1, t2), (t2, t3)                               (51)
    accel = J t, A, A - J (t - t2)                                                 (52)
    speed = J t^2/2,  J t1^2/2 + A (t - t1),  J t1^2/2 + A (t2 - t1) + A (t - t2)
            - J (t - t2)^2/2                                                      (53, 54)
with t1 = A/J and t2 - t1 = dV/A - A/J when dV = |V_b - V_a| >= A^2/J (a constant-acceleration
phase at A = ``acceleration_max``), else t1 = sqrt(dV/J), t2 = t1 and a peak J t1 < A. The
change lasts dV/A + A/J (or 2 t1) and covers (V_a + V_b)/2 of that time in length.

A speed-up starts where the faster block begins and a slow-down ends where the slower block
begins, so the speed never exceeds a block's feed inside it. Between changes the speed is
V_i exactly (the constant-feed phase of eq 47-50). s, s_dot and s_ddot are continuous and
|d^3 s/dt^3| <= J everywhere. A block too short for its changes is refused, naming its line.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

from pkm_ros.core.errors import ConfigError


@dataclass(frozen=True)
class FeedBlock:
    """A stretch of path run at one feed.

    Attributes:
        s_begin_m: Path length where it begins [m].
        s_end_m: Path length where it ends [m].
        feed_m_s: Its speed along the path [m/s].
        where: ``FILE:LINE`` of the move that begins it, for messages.
        label: What sets the feed, for messages (e.g. ``F6000`` or ``rapid_feed_m_s``).
    """

    s_begin_m: float
    s_end_m: float
    feed_m_s: float
    where: str
    label: str


@dataclass(frozen=True)
class Phase:
    """One constant-jerk piece of s(t), from its start state.

    Attributes:
        t0_s: Start time [s] (0 = start of the motion).
        s0_m: Path length at t0 [m].
        v0_m_s: Path speed at t0 [m/s].
        a0_m_s2: Path acceleration at t0 [m/s^2].
        jerk_m_s3: Constant path jerk over the phase [m/s^3].
    """

    t0_s: float
    s0_m: float
    v0_m_s: float
    a0_m_s2: float
    jerk_m_s3: float


def speed_change(v_from: float, v_to: float, acceleration_max: float,
                 jerk_max: float) -> tuple[list[tuple[float, float]], float]:
    """The (duration [s], jerk [m/s^3]) phases of eq 51 from v_from to v_to [m/s], and the
    length they cover [m]."""
    dv = abs(v_to - v_from)
    if dv == 0.0:
        return [], 0.0
    sign = 1.0 if v_to > v_from else -1.0
    A, J = acceleration_max, jerk_max
    if dv >= A * A / J:
        t1, plateau = A / J, dv / A - A / J
    else:
        t1, plateau = math.sqrt(dv / J), 0.0
    phases = [(t1, sign * J), (plateau, 0.0), (t1, -sign * J)]
    return [p for p in phases if p[0] > 0.0], 0.5 * (v_from + v_to) * (2.0 * t1 + plateau)


class FeedProfile:
    """s(t) through feed blocks, rest to rest (see the module docstring).

    Attributes:
        length_m: Total path length [m].
        duration_s: Time from rest to rest [s].
        phases: The constant-jerk phases in time order.
    """

    def __init__(self, blocks: list[FeedBlock], acceleration_max_m_s2: float,
                 jerk_max_m_s3: float) -> None:
        """Plan the profile.

        Raises:
            ConfigError: No block, a non-positive limit or feed, or a block shorter than the
                speed changes it must hold (the message names its line and the length needed).
        """
        A, J = acceleration_max_m_s2, jerk_max_m_s3
        if not (math.isfinite(A) and A > 0.0):
            raise ConfigError(f"acceleration_max_m_s2: must be > 0, got {A}")
        if not (math.isfinite(J) and J > 0.0):
            raise ConfigError(f"jerk_max_m_s3: must be > 0, got {J}")
        if not blocks:
            raise ConfigError("feed profile: no path to run")
        pieces: list[tuple[float, float]] = []
        for i, block in enumerate(blocks):
            V = block.feed_m_s
            if not (math.isfinite(V) and V > 0.0):
                raise ConfigError(f"{block.where}: {block.label}: feed must be > 0, got {V}")
            v_before = blocks[i - 1].feed_m_s if i > 0 else 0.0
            v_after = blocks[i + 1].feed_m_s if i + 1 < len(blocks) else 0.0
            speed_up, d_in = speed_change(v_before, V, A, J) if v_before < V else ([], 0.0)
            slow_down, d_out = speed_change(V, v_after, A, J) if v_after < V else ([], 0.0)
            length = block.s_end_m - block.s_begin_m
            cruise = length - d_in - d_out
            if cruise < -1e-9 * length:
                raise ConfigError(
                    f"{block.where}: {block.label}: this stretch of path at "
                    f"{V * 6e4:.6g} mm/min is {length * 1e3:.6g} mm long, but reaching and "
                    f"leaving that speed needs {(d_in + d_out) * 1e3:.6g} mm at "
                    f"acceleration_max_m_s2 = {A:g}, jerk_max_m_s3 = {J:g} (lower the feed "
                    "or raise the limits)")
            pieces += [*speed_up, (max(cruise, 0.0) / V, 0.0), *slow_down]
        self.phases: list[Phase] = []
        t = s = v = a = 0.0
        for duration, jerk in pieces:
            if duration <= 0.0:
                continue
            self.phases.append(Phase(t, s, v, a, jerk))
            s, v, a = _advance(s, v, a, jerk, duration)
            t += duration
        self.length_m = blocks[-1].s_end_m
        self.duration_s = t
        self.acceleration_max_m_s2 = A
        self.jerk_max_m_s3 = J
        self._starts = [p.t0_s for p in self.phases]

    def state(self, t: float) -> tuple[float, float, float, float]:
        """s [m], s_dot [m/s], s_ddot [m/s^2], d^3s/dt^3 [m/s^3] at t [s] from the start (at
        rest at 0 before it and at the end after it)."""
        if t <= 0.0:
            return 0.0, 0.0, 0.0, 0.0
        if t >= self.duration_s:
            return self.length_m, 0.0, 0.0, 0.0
        phase = self.phases[bisect.bisect_right(self._starts, t) - 1]
        s, v, a = _advance(phase.s0_m, phase.v0_m_s, phase.a0_m_s2, phase.jerk_m_s3,
                           t - phase.t0_s)
        return min(max(s, 0.0), self.length_m), v, a, phase.jerk_m_s3


def _advance(s: float, v: float, a: float, jerk: float, dt: float) -> tuple[float, float, float]:
    """Exact integration of constant jerk over dt."""
    return (s + dt * (v + dt * (0.5 * a + dt * jerk / 6.0)), v + dt * (a + 0.5 * dt * jerk),
            a + dt * jerk)
