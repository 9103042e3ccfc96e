"""Wall-clock pacing and timing statistics for the plant's real-time mode.

In the "realtime" timing mode the plant no longer waits for commands: it steps on absolute
`time.monotonic_ns()` deadlines t0 + k*T and applies whatever command arrived last (zero-order
hold), like a control PC whose loop is paced by a timer. This module is the part of that loop
that does not need ROS: `Pacer` meets the deadlines, `TimingStats` counts how well it did and
how late the controllers' answers came, in the figures real-time benchmarks report, and
`MicrosecondHistogram` holds the latency distributions both use.

`time.sleep` alone wakes tens to hundreds of microseconds late (timer slack), so `Pacer` sleeps
until shortly before the deadline and spins the rest. Both go through the injected ``sleep_s``:
the plant node passes its executor's ``spin_once``, so the commands' callbacks run inside the
waits, in the pacing thread itself (the spin calls it with 0 on every iteration).

The per-cycle calls (`Pacer.wait_next`, `MicrosecondHistogram.record`,
`TimingStats.record_cycle`, `TimingStats.record_arrival`) only do integer arithmetic and
index into preallocated lists of counts: no per-call containers, no logging.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

NS_PER_US = 1_000
NS_PER_S = 1_000_000_000


def _trim_trailing_zeros(counts: list[int]) -> list[int]:
    end = len(counts)
    while end and not counts[end - 1]:
        end -= 1
    return counts[:end]


class MicrosecondHistogram:
    """Counts of non-negative durations in 1 us bins, with exact min, max and mean.

    Bin i counts values in [i, i+1) us for i in 0..n_bins-1; longer values only go to
    `overflow` (and to the exact min, max, count and sum). Negative values are refused
    (ValueError): every duration recorded here comes from a monotonic clock, so a negative one
    is a bug in the caller, which a clamp to 0 would hide in the statistics.

    Attributes:
        n_bins: Number of 1 us bins.
        count: Values recorded (bins and overflow).
        overflow: Values of n_bins us or more.
        sum_ns: Exact sum of the values [ns].
        min_ns: Smallest value [ns], None while empty.
        max_ns: Largest value [ns], None while empty.
    """

    def __init__(self, n_bins: int = 1000) -> None:
        if n_bins < 1:
            raise ValueError(f"a histogram needs at least one 1 us bin, got n_bins={n_bins}")
        self.n_bins = n_bins
        # A list of Python ints: incrementing one costs a quarter of a numpy element's.
        self._bins = [0] * n_bins
        self.count = 0
        self.overflow = 0
        self.sum_ns = 0
        self.min_ns: int | None = None
        self.max_ns: int | None = None

    def record(self, value_ns: int) -> None:
        """Add one duration [ns] (an int, as monotonic clocks give).

        Raises:
            ValueError: If the value is negative.
        """
        if value_ns < 0:
            raise ValueError(f"a duration cannot be negative, got {value_ns} ns "
                             "(the clock went back, or the wrong reference time was used)")
        self.count += 1
        self.sum_ns += value_ns
        if self.min_ns is None or value_ns < self.min_ns:
            self.min_ns = value_ns
        if self.max_ns is None or value_ns > self.max_ns:
            self.max_ns = value_ns
        index = value_ns // NS_PER_US
        if index < self.n_bins:
            self._bins[index] += 1
        else:
            self.overflow += 1

    def percentile_us(self, q: float) -> float | None:
        """The nearest-rank q-th percentile [us], resolved to 1 us; None while empty.

        The nearest-rank percentile is the smallest recorded value with at least q % of the
        values at or below it (numpy's ``method="inverted_cdf"``). From the bins it is known
        to 1 us: the result is the lower edge of the bin holding it, raised to the exact
        minimum if that is higher, so it is at most 1 us below the exact value. When the
        percentile falls in the overflow, the result is the exact maximum (the only overflow
        value kept), an upper bound of the exact value.

        Args:
            q: Percentile in [0, 100].

        Raises:
            ValueError: If q is outside [0, 100].
        """
        if not 0.0 <= q <= 100.0:
            raise ValueError(f"a percentile is in [0, 100], got {q}")
        cumulative = np.cumsum(np.array(self._bins, dtype=np.int64))
        # Totals from this snapshot, not `count`, so a reader in another thread stays
        # consistent with the bins it summed.
        total = int(cumulative[-1]) + self.overflow
        if total == 0 or self.min_ns is None or self.max_ns is None:
            return None
        rank = max(1, math.ceil(q * total / 100.0))
        if rank > cumulative[-1]:
            return self.max_ns / NS_PER_US
        lower_edge_us = float(np.searchsorted(cumulative, rank, side="left"))
        return max(lower_edge_us, self.min_ns / NS_PER_US)

    def bin_counts(self) -> list[int]:
        """The bin counts, from 0 us to the last non-empty bin (trailing empty bins trimmed)."""
        return _trim_trailing_zeros(self._bins)

    def summary(self) -> dict[str, float | int | list[int] | None]:
        """JSON-ready figures: min, mean, p50, p99, max [us], count, bin counts, overflow.

        While empty, count is 0 and every figure is None (no NaN).
        """
        if self.count == 0 or self.min_ns is None or self.max_ns is None:
            figures: dict[str, float | None] = {
                "min_us": None, "mean_us": None, "p50_us": None, "p99_us": None, "max_us": None}
        else:
            figures = {"min_us": self.min_ns / NS_PER_US,
                       "mean_us": self.sum_ns / self.count / NS_PER_US,
                       "p50_us": self.percentile_us(50.0),
                       "p99_us": self.percentile_us(99.0),
                       "max_us": self.max_ns / NS_PER_US}
        return {**figures, "count": self.count, "histogram_us": self.bin_counts(),
                "overflow": self.overflow}


class WakeUp(NamedTuple):
    """One deadline of the pacing grid, as `Pacer.wait_next` met it.

    Attributes:
        index: k of the deadline t0 + k*T; it advances by 1 + missed_cycles per call.
        deadline_ns: The deadline [ns, on the pacer's clock].
        latency_ns: Clock at the return minus the deadline [ns], >= 0.
        missed_cycles: Deadlines skipped before this one, because they had all passed.
    """

    index: int
    deadline_ns: int
    latency_ns: int
    missed_cycles: int


class Pacer:
    """Waits for the deadlines t0 + k*T of a fixed grid: sleep, then spin yielding the GIL.

    As in ros2_control's control loop, an overrun brings no catch-up burst: when
    `wait_next` finds that whole deadlines have passed (the previous cycle ran long, or the
    sleep overslept), it returns at once for the latest deadline that has passed and reports
    the earlier, skipped ones in `WakeUp.missed_cycles`. The caller integrates those skipped
    steps with the held command, so the step index advances by 1 + missed_cycles per call and
    simulated time stays locked to wall time. The grid never shifts.

    Attributes:
        period_ns: T [ns].
        spin_threshold_ns: Time before the deadline when sleeping stops and spinning starts [ns].
        deadline_misses: Calls that found their deadline already passed or skipped deadlines.
            The first deadline, t0 itself, is not a miss when merely reached late: nothing ran
            before it that could overrun.
        missed_cycles: Deadlines skipped in total.
        pacing_cpu_ns: Thread CPU time spent inside `wait_next` [ns]: the spin's cost
            (sleeping costs none).
        pacing_wall_ns: Wall time spent inside `wait_next` [ns].
    """

    def __init__(self, period_ns: int,
                 clock_ns: Callable[[], int] = time.monotonic_ns,
                 sleep_s: Callable[[float], object] = time.sleep,
                 spin_threshold_ns: int = 200_000,
                 thread_cpu_ns: Callable[[], int] = time.thread_time_ns) -> None:
        """Set up the pacer; `start` fixes the grid.

        Args:
            period_ns: Loop period T [ns], > 0 (100_000 at 10 kHz).
            clock_ns: Monotonic clock [ns].
            sleep_s: Sleep [s]; it is called with 0 in the spin to release the GIL. On Linux
                time.sleep(0) is a real nap of up to the thread's timer slack (50 us by
                default), which bounds how close to the deadline the spin wakes.
            spin_threshold_ns: Sleep until this long before each deadline, then spin [ns],
                >= 0. Above T (200 us at 10 kHz) the loop never sleeps and always spins.
            thread_cpu_ns: CPU time of the calling thread [ns].

        Raises:
            ValueError: If period_ns <= 0 or spin_threshold_ns < 0.
        """
        if period_ns <= 0:
            raise ValueError(f"the pacing period must be > 0 ns, got {period_ns} ns")
        if spin_threshold_ns < 0:
            raise ValueError(f"the spin threshold must be >= 0 ns, got {spin_threshold_ns} ns")
        self.period_ns = period_ns
        self.spin_threshold_ns = spin_threshold_ns
        self._clock_ns = clock_ns
        self._sleep_s = sleep_s
        self._thread_cpu_ns = thread_cpu_ns
        self._t0_ns: int | None = None
        self._next_index = 0
        self._last_overrun_report_ns: int | None = None
        self.deadline_misses = 0
        self.missed_cycles = 0
        self.pacing_cpu_ns = 0
        self.pacing_wall_ns = 0

    def start(self, t0_ns: int | None = None) -> None:
        """Fix the grid t0 + k*T (t0 defaults to now) and zero the counters.

        The first `wait_next` returns for t0 itself, at once if t0 is not in the future.
        """
        self._t0_ns = self._clock_ns() if t0_ns is None else t0_ns
        self._next_index = 0
        self._last_overrun_report_ns = None
        self.deadline_misses = 0
        self.missed_cycles = 0
        self.pacing_cpu_ns = 0
        self.pacing_wall_ns = 0

    @property
    def t0_ns(self) -> int | None:
        """Origin of the grid [ns], None before `start`."""
        return self._t0_ns

    def wait_next(self) -> WakeUp:
        """Wait for the next deadline of the grid and say how it was met.

        Sleeps until spin_threshold_ns before the deadline, then spins on the clock calling
        sleep_s(0) each iteration, and returns at the first clock reading at or after the
        deadline. If whole periods had passed by then, the deadlines before the latest passed
        one are skipped (see the class docstring).

        Raises:
            RuntimeError: If `start` was not called.
        """
        t0_ns = self._t0_ns
        if t0_ns is None:
            raise RuntimeError("Pacer.start() must be called before wait_next()")
        cpu_entry_ns = self._thread_cpu_ns()
        entry_ns = now_ns = self._clock_ns()
        index = self._next_index
        deadline_ns = t0_ns + index * self.period_ns
        if now_ns < deadline_ns:
            sleep_until_ns = deadline_ns - self.spin_threshold_ns
            # a loop: an injected sleep may return early (an executor's spin_once does, after
            # one callback), and spinning from there would burn the CPU the sleep saves
            while now_ns < sleep_until_ns:
                self._sleep_s((sleep_until_ns - now_ns) / NS_PER_S)
                now_ns = self._clock_ns()
            while now_ns < deadline_ns:
                self._sleep_s(0)  # releases the GIL, so the executor thread runs meanwhile
                now_ns = self._clock_ns()
        missed = (now_ns - deadline_ns) // self.period_ns
        if missed:
            index += missed
            deadline_ns += missed * self.period_ns
            self.missed_cycles += missed
        if missed or (entry_ns > deadline_ns and index > 0):
            self.deadline_misses += 1
        self._next_index = index + 1
        self.pacing_wall_ns += now_ns - entry_ns
        self.pacing_cpu_ns += self._thread_cpu_ns() - cpu_entry_ns
        return WakeUp(index, deadline_ns, now_ns - deadline_ns, missed)

    def should_report_overrun(self, now_ns: int) -> bool:
        """True at most once per second of clock time: whether to log an overrun now.

        The first call is True; after a True, calls return False until now_ns is at least
        1 s later.
        """
        last_ns = self._last_overrun_report_ns
        if last_ns is not None and now_ns - last_ns < NS_PER_S:
            return False
        self._last_overrun_report_ns = now_ns
        return True


class _TopicArrivals:
    """Arrival counts and latency distribution of one topic."""

    __slots__ = ("late", "latency", "lost", "too_late")

    def __init__(self, n_bins: int) -> None:
        self.latency = MicrosecondHistogram(n_bins)
        self.late = 0
        self.too_late = 0
        self.lost = 0


def _format_diagnostic(value: float | int | None) -> str:
    # ros2_control formats with std::to_string: 6 decimals for doubles, "nan" when undefined.
    if value is None:
        return "nan"
    return str(value) if isinstance(value, int) else f"{value:.6f}"


class TimingStats:
    """What the plant reports about its real-time loop, over the whole run (no window).

    Per cycle: wake-up latency and execution time (histograms), age of the applied command in
    steps, deadline misses and missed cycles, and the intervals between cycle starts (the
    periodicity). Per topic: latency of each message from the deadline of the state it
    answers, classed as real-time ROS 2 benchmarks (iRobot's ros2-performance) do, with
    exclusive classes and exclusive boundaries: `late` if latency > 20 % of the period and
    <= one period, `too_late` if latency > one period; a latency of exactly 20 % of the period
    is on time, of exactly one period late. Messages that never came are counted by the
    caller with `lost`.

    Standard deviations are population ones (ddof=0, as ros2_control's statistics). That of
    the execution time comes from exact integer sums of the values and of their squares (no
    cancellation); that of the periodicity from Welford's running update in floats.

    Nothing is locked: read from another thread (the 1 Hz diagnostics), the figures may be
    one cycle apart from each other.

    Attributes:
        period_ns: Loop period T [ns].
        cycles: Cycles recorded.
        deadline_misses: Cycles that ended after the next deadline, or came after missed ones.
        missed_cycles: Deadlines skipped in total.
        wakeup_latency: Histogram of wake-up latencies.
        execution_time: Histogram of cycle execution times.
    """

    def __init__(self, period_ns: int, histogram_bins_us: int | None = None,
                 max_command_age_steps: int = 32) -> None:
        """Set up empty statistics.

        Args:
            period_ns: Loop period T [ns], > 0.
            histogram_bins_us: 1 us bins of each histogram; default two periods, at least
                1000, so that late arrivals are resolved.
            max_command_age_steps: Largest command age counted on its own; older ones go to
                the overflow count.

        Raises:
            ValueError: If period_ns <= 0 or max_command_age_steps < 0.
        """
        if period_ns <= 0:
            raise ValueError(f"the loop period must be > 0 ns, got {period_ns} ns")
        if max_command_age_steps < 0:
            raise ValueError(f"max_command_age_steps must be >= 0, got {max_command_age_steps}")
        self.period_ns = period_ns
        self._n_bins = (max(1000, -(-2 * period_ns // NS_PER_US)) if histogram_bins_us is None
                        else histogram_bins_us)
        self.cycles = 0
        self.deadline_misses = 0
        self.missed_cycles = 0
        self.wakeup_latency = MicrosecondHistogram(self._n_bins)
        self.execution_time = MicrosecondHistogram(self._n_bins)
        self._execution_sum_squares_ns2 = 0
        self._command_age_counts = [0] * (max_command_age_steps + 1)
        self._command_age_overflow = 0
        self._command_age_sum_steps = 0
        self._command_age_max_steps: int | None = None
        self._last_cycle_start_ns: int | None = None
        self._intervals = 0
        self._min_interval_ns: int | None = None
        self._max_interval_ns: int | None = None
        self._frequency_mean_hz = 0.0
        self._frequency_m2_hz2 = 0.0
        self._topics: dict[str, _TopicArrivals] = {}
        self._pacing_cpu_ns = 0
        self._pacing_wall_ns = 0

    def record_cycle(self, wake_latency_ns: int, execution_ns: int, command_age_steps: int,
                     missed_cycles: int, cycle_start_ns: int) -> None:
        """Add one cycle.

        Args:
            wake_latency_ns: Wake-up minus deadline [ns] (`WakeUp.latency_ns`).
            execution_ns: Time from the wake-up to the end of the cycle's work [ns].
            command_age_steps: Steps since the applied command's state was published.
            missed_cycles: Deadlines skipped before this cycle (`WakeUp.missed_cycles`).
            cycle_start_ns: Clock at the wake-up [ns], strictly increasing between cycles.

        Raises:
            ValueError: On a negative duration, age or missed count, or a cycle start not
                after the previous one.
        """
        # Checked before anything is counted, so a refused cycle leaves no partial trace.
        if wake_latency_ns < 0 or execution_ns < 0 or command_age_steps < 0 or missed_cycles < 0:
            raise ValueError(f"cycle figures cannot be negative: wake-up latency "
                             f"{wake_latency_ns} ns, execution {execution_ns} ns, command age "
                             f"{command_age_steps} steps, missed cycles {missed_cycles}")
        last_start_ns = self._last_cycle_start_ns
        if last_start_ns is not None and cycle_start_ns <= last_start_ns:
            raise ValueError(f"cycle start {cycle_start_ns} ns is not after the previous one "
                             f"({last_start_ns} ns)")
        self.wakeup_latency.record(wake_latency_ns)
        self.execution_time.record(execution_ns)
        self.cycles += 1
        self._execution_sum_squares_ns2 += execution_ns * execution_ns
        if command_age_steps < len(self._command_age_counts):
            self._command_age_counts[command_age_steps] += 1
        else:
            self._command_age_overflow += 1
        self._command_age_sum_steps += command_age_steps
        if self._command_age_max_steps is None or command_age_steps > self._command_age_max_steps:
            self._command_age_max_steps = command_age_steps
        # The cycle started at deadline + latency and ended execution later; the next deadline
        # is one period after this cycle's.
        if missed_cycles or wake_latency_ns + execution_ns > self.period_ns:
            self.deadline_misses += 1
        self.missed_cycles += missed_cycles
        self._last_cycle_start_ns = cycle_start_ns
        if last_start_ns is None:
            return
        interval_ns = cycle_start_ns - last_start_ns
        self._intervals += 1
        if self._min_interval_ns is None or interval_ns < self._min_interval_ns:
            self._min_interval_ns = interval_ns
        if self._max_interval_ns is None or interval_ns > self._max_interval_ns:
            self._max_interval_ns = interval_ns
        # Periodicity is the statistics of the instantaneous rate 1/interval, as ros2_control's.
        frequency_hz = NS_PER_S / interval_ns
        delta_hz = frequency_hz - self._frequency_mean_hz
        self._frequency_mean_hz += delta_hz / self._intervals
        self._frequency_m2_hz2 += delta_hz * (frequency_hz - self._frequency_mean_hz)

    def _topic(self, topic: str) -> _TopicArrivals:
        arrivals = self._topics.get(topic)
        if arrivals is None:
            arrivals = self._topics[topic] = _TopicArrivals(self._n_bins)
        return arrivals

    def record_arrival(self, topic: str, latency_ns: int) -> None:
        """Add one message of a loop topic, latency_ns after the deadline of its state.

        Raises:
            ValueError: If the latency is negative.
        """
        arrivals = self._topic(topic)
        arrivals.latency.record(latency_ns)
        # Integer comparisons, so the 20 % boundary is exact for any period.
        if latency_ns > self.period_ns:
            arrivals.too_late += 1
        elif 5 * latency_ns > self.period_ns:
            arrivals.late += 1

    def received(self, topic: str) -> int:
        """How many messages of ``topic`` have been recorded (`record_arrival`)."""
        arrivals = self._topics.get(topic)
        return 0 if arrivals is None else arrivals.latency.count

    def lost(self, topic: str, n: int) -> None:
        """Count n messages of a topic that never came.

        Raises:
            ValueError: If n is negative.
        """
        if n < 0:
            raise ValueError(f"a count of lost messages cannot be negative, got {n}")
        self._topic(topic).lost += n

    def record_pacing(self, pacer: Pacer) -> None:
        """Take the time ``pacer`` spent waiting for its deadlines: its wall time and the CPU
        its thread used meanwhile (spinning costs CPU, sleeping none; where the wait runs an
        executor, its callbacks are in it too)."""
        self._pacing_cpu_ns = pacer.pacing_cpu_ns
        self._pacing_wall_ns = pacer.pacing_wall_ns

    def _periodicity_hz(self) -> dict[str, float | None]:
        if self._intervals == 0 or self._min_interval_ns is None or self._max_interval_ns is None:
            return {"average": None, "standard_deviation": None, "min": None, "max": None}
        return {"average": self._frequency_mean_hz,
                "standard_deviation": math.sqrt(self._frequency_m2_hz2 / self._intervals),
                "min": NS_PER_S / self._max_interval_ns,
                "max": NS_PER_S / self._min_interval_ns}

    def _execution_std_us(self) -> float | None:
        n = self.execution_time.count
        if n == 0:
            return None
        total_ns = self.execution_time.sum_ns
        variance_ns2 = (n * self._execution_sum_squares_ns2 - total_ns * total_ns) / (n * n)
        return math.sqrt(variance_ns2) / NS_PER_US

    def _command_age_mean_steps(self) -> float | None:
        return self._command_age_sum_steps / self.cycles if self.cycles else None

    def summary(self) -> dict[str, object]:
        """The run's timing figures, JSON-ready (ints, floats, None, lists; no NaN)."""
        age_counts = _trim_trailing_zeros(self._command_age_counts)
        periodicity = self._periodicity_hz()
        return {
            "period_ns": self.period_ns,
            "rate_hz": NS_PER_S / self.period_ns,
            "cycles": self.cycles,
            "deadline_misses": self.deadline_misses,
            "missed_cycles": self.missed_cycles,
            "miss_rate": self.deadline_misses / self.cycles if self.cycles else None,
            "wakeup_latency": self.wakeup_latency.summary(),
            "execution_time": {**self.execution_time.summary(),
                               "std_us": self._execution_std_us()},
            "periodicity": {f"{name}_hz": value for name, value in periodicity.items()},
            "command_age_steps": {"counts": age_counts,
                                  "overflow": self._command_age_overflow,
                                  "mean": self._command_age_mean_steps(),
                                  "max": None if self._command_age_max_steps is None
                                  else int(self._command_age_max_steps)},
            "pacing": {"wall_s": self._pacing_wall_ns / NS_PER_S,
                       "cpu_s": self._pacing_cpu_ns / NS_PER_S},
            "topics": {topic: {"received": arrivals.latency.count,
                               "late": arrivals.late,
                               "too_late": arrivals.too_late,
                               "lost": arrivals.lost,
                               "latency": arrivals.latency.summary()}
                       for topic, arrivals in self._topics.items()},
        }

    def diagnostics(self) -> dict[str, str]:
        """Key/values for a /diagnostics status, with ros2_control's key names and units.

        `periodicity.*` in Hz, `execution_time.*` and `wakeup_latency.*` in us, counts as
        integers; floats with 6 decimals and "nan" while undefined, as ros2_control's.
        """
        periodicity = self._periodicity_hz()
        execution = self.execution_time
        values: dict[str, float | int | None] = {
            "periodicity.average": periodicity["average"],
            "periodicity.standard_deviation": periodicity["standard_deviation"],
            "periodicity.min": periodicity["min"],
            "periodicity.max": periodicity["max"],
            "execution_time.average":
                execution.sum_ns / execution.count / NS_PER_US if execution.count else None,
            "execution_time.standard_deviation": self._execution_std_us(),
            "execution_time.min":
                None if execution.min_ns is None else execution.min_ns / NS_PER_US,
            "execution_time.max":
                None if execution.max_ns is None else execution.max_ns / NS_PER_US,
            "wakeup_latency.p50": self.wakeup_latency.percentile_us(50.0),
            "wakeup_latency.p99": self.wakeup_latency.percentile_us(99.0),
            "wakeup_latency.max": None if self.wakeup_latency.max_ns is None
                else self.wakeup_latency.max_ns / NS_PER_US,
            "cycles": self.cycles,
            "deadline_misses": self.deadline_misses,
            "missed_cycles": self.missed_cycles,
            "command_age.mean": self._command_age_mean_steps(),
            "command_age.max": self._command_age_max_steps,
        }
        return {key: _format_diagnostic(value) for key, value in values.items()}


class ReceiverArrivals:
    """Loop-topic arrivals at a node that does not pace the loop (a controller), classed in
    a `TimingStats` against the plant's deadline grid t0 + k*T.

    The plant starts its clock with the first command and says when (status `plant/timing`,
    ``t0_monotonic_ns``; CLOCK_MONOTONIC is one clock for every process on the machine), so
    what came before that (state 0, the first reference chunks) waits here until t0 is
    known, then is classed with latency 0: it came before its deadline. A message is counted
    once, under the step it carries (the first of a chunk); one for a step not after the last
    counted of its topic (a repeat: the plant's warm-up re-sends state 0) is not counted.
    A new t0 (the plant paused and restarted on a new grid) classes what comes after it.
    """

    def __init__(self, period_ns: int) -> None:
        """Set up empty statistics for loop period ``period_ns`` [ns] (> 0).

        Raises:
            ValueError: If period_ns <= 0.
        """
        self.stats = TimingStats(period_ns)
        self._t0_ns: int | None = None
        self._before_t0: list[tuple[str, int]] = []
        self._last_step: dict[str, int] = {}

    @property
    def t0_ns(self) -> int | None:
        """The plant's deadline of step 0 [ns of time.monotonic_ns()], None until known."""
        return self._t0_ns

    def set_t0(self, t0_ns: int) -> None:
        """Take the plant's deadline of step 0 [ns], and class what came before it."""
        self._t0_ns = t0_ns
        for topic, _ in self._before_t0:
            self.stats.record_arrival(topic, 0)
        self._before_t0.clear()

    def arrived(self, topic: str, step: int, now_ns: int) -> None:
        """Count one message of ``topic`` for ``step``, received at ``now_ns`` [ns]."""
        if step <= self._last_step.get(topic, -1):
            return
        self._last_step[topic] = step
        t0_ns = self._t0_ns
        if t0_ns is None:
            self._before_t0.append((topic, step))
            return
        self.stats.record_arrival(topic, max(0, now_ns - (t0_ns + step * self.stats.period_ns)))


def missing_chunks(chunks: list[tuple[int, int]], n_points: int) -> int:
    """How many chunks of a stream of ``n_points`` points (steps 0 .. n_points - 1, in
    chunks of equal length but the last) never came, from those that did.

    Args:
        chunks: (first step, number of points) of each chunk that came, in any order.
        n_points: Points the stream covers in all.

    Returns:
        The chunks of the gaps between (and around) those received, each gap counted in
        whole chunks of the longest length received; 1 if none came (at least one was
        lost; with none, their length is unknown).
    """
    if not chunks:
        return 1 if n_points > 0 else 0
    length = max(n for _, n in chunks)
    lost, covered = 0, 0
    for first, n in sorted(chunks):
        if first > covered:
            lost += -(-(first - covered) // length)
        covered = max(covered, first + n)
    if n_points > covered:
        lost += -(-(n_points - covered) // length)
    return lost
