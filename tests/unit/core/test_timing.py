"""Pacing on absolute deadlines and timing statistics, on a synthetic clock (no wall time)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.timing import (
    MicrosecondHistogram,
    Pacer,
    ReceiverArrivals,
    TimingStats,
    missing_chunks,
)

ROS2_CONTROL_KEYS = (
    "periodicity.average", "periodicity.standard_deviation", "periodicity.min",
    "periodicity.max", "execution_time.average", "execution_time.standard_deviation",
    "execution_time.min", "execution_time.max")


class FakeClock:
    """A settable clock [ns] whose sleep advances it by the request plus a scripted oversleep.

    A spin iteration, sleep_s(0), takes spin_step_ns of time and of thread CPU; a real sleep
    takes no CPU.
    """

    def __init__(self, now_ns: int = 0, spin_step_ns: int = 1_000,
                 oversleeps_ns: tuple[int, ...] = ()) -> None:
        self.now_ns = now_ns
        self.cpu_ns = 0
        self.spin_step_ns = spin_step_ns
        self.oversleeps_ns = list(oversleeps_ns)
        self.sleeps_s: list[float] = []

    def clock_ns(self) -> int:
        return self.now_ns

    def thread_cpu_ns(self) -> int:
        return self.cpu_ns

    def sleep_s(self, duration_s: float) -> None:
        self.sleeps_s.append(duration_s)
        if duration_s == 0:
            self.now_ns += self.spin_step_ns
            self.cpu_ns += self.spin_step_ns
        else:
            oversleep_ns = self.oversleeps_ns.pop(0) if self.oversleeps_ns else 0
            self.now_ns += round(duration_s * 1e9) + oversleep_ns

    def pacer(self, period_ns: int, spin_threshold_ns: int = 200_000) -> Pacer:
        return Pacer(period_ns, clock_ns=self.clock_ns, sleep_s=self.sleep_s,
                     spin_threshold_ns=spin_threshold_ns, thread_cpu_ns=self.thread_cpu_ns)


def _started(clock: FakeClock, period_ns: int, spin_threshold_ns: int = 200_000) -> Pacer:
    pacer = clock.pacer(period_ns, spin_threshold_ns)
    pacer.start(t0_ns=0)
    pacer.wait_next()
    clock.sleeps_s.clear()
    return pacer


# ---- MicrosecondHistogram -------------------------------------------------------------------

def test_histogram_percentiles_match_numpy_within_1_us() -> None:
    """On 20 000 latencies the 1 us percentiles are at most 1 us below numpy's nearest-rank
    ones and within 1 us of its interpolated ones; min, mean and max are exact."""
    rng = np.random.default_rng(7)
    values_ns = rng.gamma(2.0, 20_000.0, size=20_000).astype(np.int64)
    histogram = MicrosecondHistogram()
    for value_ns in values_ns.tolist():
        histogram.record(value_ns)
    values_us = values_ns / 1e3
    for q in (0.0, 1.0, 50.0, 90.0, 99.0, 100.0):
        ours = histogram.percentile_us(q)
        nearest_rank = np.percentile(values_us, q, method="inverted_cdf")
        assert ours is not None and 0.0 <= nearest_rank - ours < 1.0
        assert_allclose(ours, np.percentile(values_us, q), rtol=0, atol=1.0)
    summary = histogram.summary()
    assert summary["count"] == 20_000 and summary["overflow"] == 0
    assert_allclose(summary["mean_us"], values_us.mean(), rtol=1e-12)
    assert summary["min_us"] == values_us.min() and summary["max_us"] == values_us.max()
    assert sum(summary["histogram_us"]) == 20_000


def test_histogram_counts_the_overflow_and_gives_its_percentile_as_the_exact_max() -> None:
    """With 10 bins, 10 us and 50 ms overflow; p99 in the overflow is the exact maximum."""
    histogram = MicrosecondHistogram(n_bins=10)
    for value_ns in (0, 9_999, 10_000, 50_000_000):
        histogram.record(value_ns)
    assert histogram.overflow == 2 and histogram.count == 4
    assert histogram.bin_counts() == [1, 0, 0, 0, 0, 0, 0, 0, 0, 1]
    assert histogram.percentile_us(99.0) == 50_000.0
    assert histogram.percentile_us(50.0) == 9.0


def test_histogram_trims_trailing_empty_bins_and_raises_a_percentile_to_the_minimum() -> None:
    """One value of 2.5 us gives bins [0, 0, 1] and a p50 of 2.5 us, not the bin edge 2 us."""
    histogram = MicrosecondHistogram()
    histogram.record(2_500)
    assert histogram.bin_counts() == [0, 0, 1]
    assert histogram.percentile_us(50.0) == 2.5


def test_empty_histogram_summary_has_count_0_and_no_figures() -> None:
    """An empty histogram summarises to count 0 and None figures, serialisable without NaN."""
    summary = MicrosecondHistogram().summary()
    assert summary == {"min_us": None, "mean_us": None, "p50_us": None, "p99_us": None,
                       "max_us": None, "count": 0, "histogram_us": [], "overflow": 0}
    json.dumps(summary, allow_nan=False)


def test_histogram_refuses_negative_values_bad_percentiles_and_no_bins() -> None:
    """A negative duration, a percentile outside [0, 100] and 0 bins are errors."""
    histogram = MicrosecondHistogram()
    with pytest.raises(ValueError, match="cannot be negative"):
        histogram.record(-1)
    assert histogram.count == 0
    with pytest.raises(ValueError, match=r"\[0, 100\]"):
        histogram.percentile_us(100.5)
    with pytest.raises(ValueError, match="at least one"):
        MicrosecondHistogram(n_bins=0)


# ---- Pacer ----------------------------------------------------------------------------------

def test_first_wait_returns_at_once_for_t0() -> None:
    """After start(), the first deadline is t0 itself: index 0, no sleep, latency 0."""
    clock = FakeClock(now_ns=5_000)
    pacer = clock.pacer(1_000_000)
    pacer.start()
    wake = pacer.wait_next()
    assert (wake.index, wake.deadline_ns, wake.latency_ns, wake.missed_cycles) == (0, 5_000, 0, 0)
    assert clock.sleeps_s == [] and pacer.deadline_misses == 0


def test_without_spin_the_latency_is_the_oversleep() -> None:
    """With a spin threshold of 0 the pacer sleeps to the deadline and wakes 87 us late."""
    clock = FakeClock(oversleeps_ns=(87_000,))
    pacer = _started(clock, 1_000_000, spin_threshold_ns=0)
    clock.now_ns = 300_000
    wake = pacer.wait_next()
    assert_allclose(clock.sleeps_s, [700e-6], rtol=0, atol=1e-12)
    assert (wake.index, wake.deadline_ns, wake.latency_ns, wake.missed_cycles) == (
        1, 1_000_000, 87_000, 0)
    assert pacer.deadline_misses == 0


def test_sleep_stops_threshold_before_the_deadline_and_the_spin_ends_at_it() -> None:
    """Sleep is asked until deadline - 200 us; an 87 us oversleep is absorbed by the spin,
    which yields with sleep_s(0) each iteration and ends on the deadline."""
    clock = FakeClock(oversleeps_ns=(87_000,))
    pacer = _started(clock, 1_000_000)
    clock.now_ns = 300_000
    wake = pacer.wait_next()
    assert_allclose(clock.sleeps_s[0], 500e-6, rtol=0, atol=1e-12)
    assert clock.sleeps_s[1:] == [0] * 113
    assert (wake.deadline_ns, wake.latency_ns) == (1_000_000, 0)


def test_threshold_above_the_period_only_spins() -> None:
    """At 10 kHz with a 200 us threshold every wait is spent spinning, never sleeping."""
    clock = FakeClock()
    pacer = _started(clock, 100_000)
    clock.now_ns = 40_000
    wake = pacer.wait_next()
    assert set(clock.sleeps_s) == {0} and len(clock.sleeps_s) == 60
    assert (wake.index, wake.deadline_ns, wake.latency_ns) == (1, 100_000, 0)


def test_overrun_of_3_5_periods_skips_3_deadlines_and_stays_on_the_grid() -> None:
    """Entered 3.5 periods after its deadline, wait_next returns at once for the latest passed
    deadline with missed_cycles 3; the next deadline is still t0 + k*T."""
    clock = FakeClock()
    pacer = _started(clock, 100_000)
    clock.now_ns = 100_000 + 350_000
    wake = pacer.wait_next()
    assert clock.sleeps_s == []
    assert (wake.index, wake.deadline_ns, wake.latency_ns, wake.missed_cycles) == (
        4, 400_000, 50_000, 3)
    assert pacer.missed_cycles == 3 and pacer.deadline_misses == 1
    following = pacer.wait_next()
    assert (following.index, following.deadline_ns, following.missed_cycles) == (5, 500_000, 0)
    assert following.latency_ns == 0 and pacer.deadline_misses == 1


def test_entering_after_the_deadline_by_less_than_a_period_is_a_miss_but_skips_nothing() -> None:
    """Entered 30 us after deadline 1, wait_next serves it at once: a miss, no missed cycle."""
    clock = FakeClock()
    pacer = _started(clock, 100_000)
    clock.now_ns = 130_000
    wake = pacer.wait_next()
    assert (wake.index, wake.latency_ns, wake.missed_cycles) == (1, 30_000, 0)
    assert pacer.deadline_misses == 1 and pacer.missed_cycles == 0


def test_reaching_t0_late_is_not_a_miss_unless_whole_periods_passed() -> None:
    """The first deadline reached 30 us late is no miss; reached 2.3 periods late, it is."""
    clock = FakeClock(now_ns=30_000)
    pacer = clock.pacer(100_000)
    pacer.start(t0_ns=0)
    assert pacer.wait_next().latency_ns == 30_000 and pacer.deadline_misses == 0
    clock.now_ns = 230_000
    pacer.start(t0_ns=0)
    wake = pacer.wait_next()
    assert (wake.index, wake.missed_cycles, pacer.deadline_misses) == (2, 2, 1)


def test_an_oversleep_past_whole_periods_skips_them_too() -> None:
    """A sleep 260 us too long past deadline 1 (T = 100 us) serves deadline 3, missing 2."""
    clock = FakeClock(oversleeps_ns=(260_000,))
    pacer = _started(clock, 100_000, spin_threshold_ns=0)
    clock.now_ns = 50_000
    wake = pacer.wait_next()
    assert (wake.index, wake.deadline_ns, wake.latency_ns, wake.missed_cycles) == (
        3, 300_000, 60_000, 2)
    assert pacer.deadline_misses == 1


def test_steps_advanced_by_one_plus_missed_cycles_stay_locked_to_the_grid() -> None:
    """Counting 1 + missed_cycles steps per wake-up, the step count always equals index + 1,
    whatever the cycles cost, so simulated time t0 + steps*T tracks the deadlines."""
    clock = FakeClock()
    pacer = clock.pacer(100_000)
    pacer.start(t0_ns=0)
    steps = 0
    for execution_ns in (30_000, 250_000, 90_000, 1_000_000, 10_000, 0):
        wake = pacer.wait_next()
        steps += 1 + wake.missed_cycles
        assert steps == wake.index + 1 and wake.deadline_ns == wake.index * 100_000
        clock.now_ns += execution_ns
    assert pacer.missed_cycles == steps - 6


def test_overrun_reports_are_limited_to_one_per_second() -> None:
    """should_report_overrun is True first, then again only once 1 s has passed since."""
    pacer = FakeClock().pacer(100_000)
    answers = [pacer.should_report_overrun(t_ns) for t_ns in
               (0, 1, 999_999_999, 1_000_000_000, 1_500_000_000, 2_000_000_000)]
    assert answers == [True, False, False, True, False, True]


def test_pacing_cpu_counts_the_spin_and_wall_counts_the_whole_wait() -> None:
    """From 300 us to deadline 1 ms: 700 us of wall time, of which the 113 us spun is CPU."""
    clock = FakeClock(oversleeps_ns=(87_000,))
    pacer = _started(clock, 1_000_000)
    clock.now_ns = 300_000
    pacer.wait_next()
    assert pacer.pacing_wall_ns == 700_000 and pacer.pacing_cpu_ns == 113_000


def test_pacer_refuses_bad_periods_thresholds_and_waits_before_start() -> None:
    """A period <= 0 and a negative spin threshold are errors; so is waiting before start()."""
    for period_ns in (0, -100_000):
        with pytest.raises(ValueError, match="period must be > 0 ns"):
            Pacer(period_ns)
    with pytest.raises(ValueError, match="spin threshold must be >= 0 ns"):
        Pacer(100_000, spin_threshold_ns=-1)
    with pytest.raises(RuntimeError, match=r"start\(\)"):
        Pacer(100_000).wait_next()


# ---- TimingStats ----------------------------------------------------------------------------

def test_arrival_classes_have_exclusive_boundaries_at_20_percent_and_one_period() -> None:
    """At T = 100 us, 20 us is on time, 20.001 us late, 100 us late, 100.001 us too late; with
    T = 333.333 us the 20 % boundary (66.6666 us) is exact."""
    stats = TimingStats(100_000)
    for latency_ns in (0, 20_000, 20_001, 100_000, 100_001):
        stats.record_arrival("joint_states", latency_ns)
    topic = stats.summary()["topics"]["joint_states"]
    assert (topic["received"], topic["late"], topic["too_late"]) == (5, 2, 1)
    odd = TimingStats(333_333)
    odd.record_arrival("command", 66_666)
    odd.record_arrival("command", 66_667)
    assert odd.summary()["topics"]["command"]["late"] == 1


def test_received_counts_the_recorded_arrivals_of_one_topic() -> None:
    """received() is the number of record_arrival calls for that topic, 0 for one unseen."""
    stats = TimingStats(100_000)
    for latency_ns in (0, 50_000, 200_000):
        stats.record_arrival("state", latency_ns)
    stats.lost("state", 4)
    assert (stats.received("state"), stats.received("never")) == (3, 0)


def test_receiver_arrivals_wait_for_t0_then_class_on_the_plants_grid() -> None:
    """At T = 1 ms: what came before t0 is classed on time once t0 is known; after it, a
    state for step k received at t0 + k*T + 0.3 ms is late, + 1.5 ms too late, + 0.1 ms on
    time; a repeat of a step, or an older one, is not counted."""
    arrivals = ReceiverArrivals(1_000_000)
    assert arrivals.t0_ns is None
    arrivals.arrived("state", 0, 5_000_000)
    arrivals.arrived("state", 0, 5_100_000)  # the warm-up's re-send of state 0
    assert arrivals.stats.received("state") == 0
    t0_ns = 7_000_000
    arrivals.set_t0(t0_ns)
    assert arrivals.t0_ns == t0_ns and arrivals.stats.received("state") == 1
    arrivals.arrived("state", 1, t0_ns + 1_000_000 + 300_000)
    arrivals.arrived("state", 2, t0_ns + 2_000_000 + 1_500_000)
    arrivals.arrived("state", 4, t0_ns + 4_000_000 + 100_000)
    arrivals.arrived("state", 3, t0_ns + 5_000_000)  # older than one counted: not counted
    topic = arrivals.stats.summary()["topics"]["state"]
    assert (topic["received"], topic["late"], topic["too_late"]) == (4, 1, 1)
    assert topic["latency"]["min_us"] == 0.0 and topic["latency"]["max_us"] == 1_500.0


def test_receiver_arrivals_after_a_new_t0_use_the_new_grid() -> None:
    """A plant that paused restarts its grid: a state received 0.1 ms after its deadline on
    the new grid is on time, though hours late on the old one; one before its deadline has
    latency 0."""
    arrivals = ReceiverArrivals(1_000_000)
    arrivals.set_t0(0)
    arrivals.set_t0(3_600_000_000_000)
    arrivals.arrived("state", 10, 3_600_000_000_000 + 10_000_000 + 100_000)
    arrivals.arrived("state", 20, 3_600_000_000_000)
    topic = arrivals.stats.summary()["topics"]["state"]
    assert (topic["received"], topic["late"], topic["too_late"]) == (2, 0, 0)
    assert topic["latency"]["min_us"] == 0.0 and topic["latency"]["max_us"] == 100.0


def test_missing_chunks_counts_the_gaps_in_whole_chunks() -> None:
    """Chunks of 50 points over 301 points (7 chunks, the last of 1 point): all received, none
    missing in any order; without the second and the last, 2; without the first three, 3; a
    shorter last chunk does not set the length; with none received, at least 1."""
    chunks = [(50 * i, 50) for i in range(6)] + [(300, 1)]
    assert missing_chunks(chunks, 301) == 0
    assert missing_chunks(list(reversed(chunks)), 301) == 0
    assert missing_chunks([c for c in chunks if c[0] not in (50, 300)], 301) == 2
    assert missing_chunks(chunks[3:], 301) == 3
    assert missing_chunks([(300, 1), (0, 50)], 301) == 5
    assert missing_chunks([], 301) == 1
    assert missing_chunks([], 0) == 0


def test_lost_messages_add_up_per_topic() -> None:
    """lost() adds to a topic's count, creates a topic that never delivered, refuses n < 0."""
    stats = TimingStats(100_000)
    stats.record_arrival("command", 5_000)
    stats.lost("command", 3)
    stats.lost("command", 2)
    stats.lost("silent", 7)
    topics = stats.summary()["topics"]
    assert (topics["command"]["received"], topics["command"]["lost"]) == (1, 5)
    assert (topics["silent"]["received"], topics["silent"]["lost"]) == (0, 7)
    with pytest.raises(ValueError, match="lost"):
        stats.lost("command", -1)


def test_deadline_misses_and_miss_rate() -> None:
    """Ending exactly at the next deadline is no miss, 1 ns later is, so are missed cycles."""
    stats = TimingStats(100_000)
    cycles = ((10_000, 50_000, 0), (10_000, 90_000, 0), (10_000, 90_001, 0), (0, 10_000, 2))
    for k, (latency_ns, execution_ns, missed) in enumerate(cycles):
        stats.record_cycle(latency_ns, execution_ns, 1, missed, 1_000_000 * k)
    summary = stats.summary()
    assert (summary["cycles"], summary["deadline_misses"], summary["missed_cycles"]) == (4, 2, 2)
    assert_allclose(summary["miss_rate"], 0.5, rtol=1e-12)


def test_periodicity_in_hz_from_the_cycle_start_intervals() -> None:
    """Intervals of 100, 200 and 50 us are rates of 10, 5 and 20 kHz: the average and
    population deviation of those, min from the longest interval, max from the shortest."""
    stats = TimingStats(100_000)
    for start_ns in (0, 100_000, 300_000, 350_000):
        stats.record_cycle(0, 10_000, 0, 0, start_ns)
    rates_hz = np.array([10_000.0, 5_000.0, 20_000.0])
    diagnostics = {key: float(value) for key, value in stats.diagnostics().items()}
    assert_allclose(diagnostics["periodicity.average"], rates_hz.mean(), rtol=1e-9)
    assert_allclose(diagnostics["periodicity.standard_deviation"], rates_hz.std(), rtol=1e-9)
    assert_allclose(diagnostics["periodicity.min"], 5_000.0, rtol=1e-12)
    assert_allclose(diagnostics["periodicity.max"], 20_000.0, rtol=1e-12)
    periodicity = stats.summary()["periodicity"]
    assert_allclose(periodicity["average_hz"], rates_hz.mean(), rtol=1e-12)


def test_execution_time_diagnostics_are_in_microseconds() -> None:
    """Execution times of 10, 20 and 60 us give average 30 us, min 10, max 60 and the
    population deviation, under ros2_control's execution_time keys."""
    stats = TimingStats(100_000)
    for k, execution_ns in enumerate((10_000, 20_000, 60_000)):
        stats.record_cycle(1_000, execution_ns, 0, 0, 100_000 * k)
    diagnostics = stats.diagnostics()
    assert_allclose(float(diagnostics["execution_time.average"]), 30.0, rtol=1e-9)
    assert_allclose(float(diagnostics["execution_time.standard_deviation"]),
                    np.std([10.0, 20.0, 60.0]), rtol=1e-6)
    assert_allclose(float(diagnostics["execution_time.min"]), 10.0, rtol=1e-12)
    assert_allclose(float(diagnostics["execution_time.max"]), 60.0, rtol=1e-12)
    assert_allclose(stats.summary()["execution_time"]["std_us"], np.std([10.0, 20.0, 60.0]),
                    rtol=1e-12)


def test_command_age_counts_overflow_mean_and_max() -> None:
    """Ages 0, 1, 1 and 40 with 32 counted on their own: counts [1, 2], 1 overflow, mean
    10.5 steps, max 40."""
    stats = TimingStats(100_000, max_command_age_steps=32)
    for k, age in enumerate((0, 1, 1, 40)):
        stats.record_cycle(0, 10_000, age, 0, 100_000 * k)
    age_summary = stats.summary()["command_age_steps"]
    assert age_summary["counts"] == [1, 2] and age_summary["overflow"] == 1
    assert_allclose(age_summary["mean"], 10.5, rtol=1e-12)
    assert age_summary["max"] == 40 and stats.diagnostics()["command_age.max"] == "40"


def test_diagnostics_are_strings_with_nan_while_undefined() -> None:
    """Every diagnostic value is a string; before any cycle the figures read "nan" and the
    counts "0"; after cycles the ros2_control keys parse as finite floats."""
    stats = TimingStats(100_000)
    empty = stats.diagnostics()
    assert set(ROS2_CONTROL_KEYS) <= set(empty)
    assert all(isinstance(value, str) for value in empty.values())
    assert empty["periodicity.average"] == "nan" and empty["deadline_misses"] == "0"
    for k in range(3):
        stats.record_cycle(2_000, 30_000, 1, 0, 100_000 * k)
    filled = stats.diagnostics()
    assert all(isinstance(value, str) for value in filled.values())
    assert all(math.isfinite(float(filled[key])) for key in ROS2_CONTROL_KEYS)
    assert_allclose(float(filled["wakeup_latency.p99"]), 2.0, rtol=1e-12)


def test_summary_is_json_serialisable_without_nan_empty_or_filled() -> None:
    """The summary dumps to strict JSON (no NaN) before any cycle and after a mixed run."""
    stats = TimingStats(500_000)
    empty = stats.summary()
    json.dumps(empty, allow_nan=False)
    assert empty["cycles"] == 0 and empty["miss_rate"] is None
    assert empty["periodicity"]["average_hz"] is None
    starts_ns = (0, 1_000_000, 1_500_000, 2_500_000, 3_000_000)
    for k, start_ns in enumerate(starts_ns):
        stats.record_cycle(3_000 * k, 40_000, k, k % 2, start_ns)
        stats.record_arrival("command", 300_000 * k)
    stats.lost("command", 1)
    filled = json.loads(json.dumps(stats.summary(), allow_nan=False))
    assert filled["rate_hz"] == 2_000.0 and filled["cycles"] == 5
    assert (filled["topics"]["command"]["late"], filled["topics"]["command"]["too_late"]) == (1, 3)


def test_default_histograms_resolve_two_periods() -> None:
    """At 1 kHz the histograms have 2000 bins, so a 1.5 ms arrival is binned, not overflow."""
    stats = TimingStats(1_000_000)
    stats.record_arrival("command", 1_500_000)
    latency = stats.summary()["topics"]["command"]["latency"]
    assert latency["overflow"] == 0 and latency["p50_us"] == 1_500.0


def test_timing_stats_refuse_bad_periods_negative_figures_and_backward_starts() -> None:
    """A period <= 0 is an error; a cycle with a negative figure or starting no later than the
    previous one is refused without counting anything."""
    with pytest.raises(ValueError, match="period must be > 0 ns"):
        TimingStats(0)
    stats = TimingStats(100_000)
    stats.record_cycle(0, 10_000, 0, 0, 1_000)
    for bad in ((-1, 10_000, 0, 0, 200_000), (0, -1, 0, 0, 200_000), (0, 10_000, -1, 0, 200_000),
                (0, 10_000, 0, -1, 200_000)):
        with pytest.raises(ValueError, match="cannot be negative"):
            stats.record_cycle(*bad)
    with pytest.raises(ValueError, match="not after the previous"):
        stats.record_cycle(0, 10_000, 0, 0, 1_000)
    assert stats.cycles == 1 and stats.execution_time.count == 1
