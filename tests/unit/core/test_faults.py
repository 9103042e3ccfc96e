"""Fault injection's core: faults read from YAML and ``--fault``, refused when malformed or
not runnable, and the per-receiver decisions (drop, delay, freeze), exact and reproducible."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.faults import (
    HELD,
    FaultEvent,
    FaultSpec,
    ReceiverFaults,
    check_nodes,
    check_seed,
    check_timing,
    check_windows,
    parse_fault_option,
    parse_faults,
)

PERIOD_10KHZ_NS = 100_000
WHERE = "veloce_p2p_pd.faults"


def receiver(*specs: FaultSpec, topic: str = "command", node: str = "controller",
             seed: int = 0, width: int = 2, period_ns: int = PERIOD_10KHZ_NS) -> ReceiverFaults:
    """The receiver of ``topic`` for ``node`` applying ``specs`` (the run's whole list)."""
    return ReceiverFaults.for_receiver(specs, topic, node, period_ns, seed, width)


def decisions(faults: ReceiverFaults, n_steps: int) -> np.ndarray:
    """The source step `ReceiverFaults.decide` gives for steps 0 .. n_steps - 1."""
    return np.array([faults.decide(k) for k in range(n_steps)])


def message(k: int) -> np.ndarray:
    """A recognisable message of step k: (k + 1, -(k + 1))."""
    return np.array([k + 1.0, -(k + 1.0)])


def applied(faults: ReceiverFaults, n_steps: int) -> np.ndarray:
    """The values the receiver uses at steps 0 .. n_steps - 1, given `message`."""
    return np.array([faults.apply(k, message(k)) for k in range(n_steps)])


# -- reading --------------------------------------------------------------------------------
def test_yaml_mappings_are_read_with_their_defaults() -> None:
    """Each kind's mapping gives its FaultSpec; at_s defaults to 0, duration_s and node to
    None (to the end, every controller)."""
    faults = parse_faults([
        {"kind": "drop", "topic": "command", "probability": 0.1},
        {"kind": "delay", "topic": "state", "steps": 3, "at_s": 0.1, "duration_s": 0.05,
         "node": "my_pd"},
        {"kind": "freeze", "ms": 20, "at_s": 0.15},
        {"kind": "kill", "node": "controller", "at_s": 0.2},
    ], WHERE, duration_s=0.3)
    assert faults == (
        FaultSpec("drop", topic="command", probability=0.1),
        FaultSpec("delay", topic="state", steps=3, at_s=0.1, duration_s=0.05, node="my_pd"),
        FaultSpec("freeze", ms=20.0, at_s=0.15),
        FaultSpec("kill", at_s=0.2, node="controller"),
    )
    assert faults[1].origin == f"{WHERE}[1]"


def test_yaml_reads_an_exponent_pyyaml_leaves_as_a_string() -> None:
    """``probability: 1.0e-3`` (a string to YAML 1.1) is the number 0.001."""
    (fault,) = parse_faults([{"kind": "drop", "topic": "state", "probability": "1.0e-3"}],
                            WHERE, 1.0)
    assert_allclose(fault.probability, 1e-3, rtol=0.0, atol=0.0)


@pytest.mark.parametrize(("option", "mapping"), [
    ("drop:command:p=0.1@0.2+0.1", {"kind": "drop", "topic": "command", "probability": 0.1,
                                    "at_s": 0.2, "duration_s": 0.1}),
    ("drop:state:probability=1:node=my_pd", {"kind": "drop", "topic": "state",
                                             "probability": 1, "node": "my_pd"}),
    ("delay:state:steps=3@0.1+0.05", {"kind": "delay", "topic": "state", "steps": 3,
                                      "at_s": 0.1, "duration_s": 0.05}),
    ("freeze:controller:ms=20@0.15", {"kind": "freeze", "node": "controller", "ms": 20,
                                      "at_s": 0.15}),
    ("freeze:ms=2.5", {"kind": "freeze", "ms": 2.5}),
    ("kill:controller@0.2", {"kind": "kill", "node": "controller", "at_s": 0.2}),
    ("drop:command:p=0.5@1e-3+2e+1", {"kind": "drop", "topic": "command", "probability": 0.5,
                                      "at_s": 0.001, "duration_s": 20.0}),
])
def test_an_option_gives_the_same_spec_as_its_yaml_mapping(option: str,
                                                           mapping: dict[str, Any]) -> None:
    """``--fault`` text and the YAML mapping with the same values give equal FaultSpecs."""
    (from_yaml,) = parse_faults([mapping], WHERE, duration_s=30.0)
    assert parse_fault_option(option) == from_yaml


@pytest.mark.parametrize("option", ["drop:command:p=0.1@0.2+0.1", "drop:state:p=1:node=a_b",
                                    "delay:command:steps=7", "freeze:ms=20@0.15",
                                    "freeze:my_pd:ms=0.3@0.0001", "kill:plant@0.2"])
def test_a_spec_reads_back_identical_from_its_option_and_its_mapping(option: str) -> None:
    """to_option and to_mapping (what a bag embeds) both read back as the same spec."""
    fault = parse_fault_option(option)
    assert parse_fault_option(fault.to_option()) == fault
    assert parse_faults([fault.to_mapping()], WHERE, duration_s=1.0) == (fault,)
    assert "\n" not in fault.describe() and fault.kind in fault.describe()


def test_no_list_and_an_empty_list_are_no_faults() -> None:
    """``faults: null`` and ``faults: []`` (a variant clearing its parent's) give none."""
    assert parse_faults(None, WHERE, 1.0) == ()
    assert parse_faults([], WHERE, 1.0) == ()


@pytest.mark.parametrize(("entry", "match"), [
    ({"kind": "drop", "topic": "command", "probabilty": 0.1},
     r"faults\[0\]: unknown key 'probabilty' \(did you mean 'probability'\?\)"),
    ({"kind": "drop", "topic": "command", "probability": 1.5},
     r"faults\[0\]\.probability: must be <= 1, got 1.5"),
    ({"kind": "drop", "topic": "command", "probability": -0.1},
     r"faults\[0\]\.probability: must be >= 0"),
    ({"kind": "delay", "topic": "command", "steps": 0}, r"faults\[0\]\.steps: must be >= 1"),
    ({"kind": "delay", "topic": "command", "steps": 1.5},
     r"faults\[0\]\.steps: expected an integer, got 1.5"),
    ({"kind": "drop", "topic": "command", "probability": 0.1, "at_s": 0.5},
     r"faults\[0\]\.at_s: 0.5 s is not before the end of the run \(duration_s 0.3 s\)"),
    ({"kind": "drop", "topic": "command", "probability": 0.1, "at_s": -0.1},
     r"faults\[0\]\.at_s: must be >= 0"),
    ({"kind": "drop", "probability": 0.1},
     r"faults\[0\]\.topic: missing \(a drop fault needs it: one of command, state\)"),
    ({"kind": "delay", "topic": "position", "steps": 2},
     r"faults\[0\]\.topic: expected one of command, state, got 'position'"),
    ({"kind": "drop", "topic": "command", "probability": 0.1, "steps": 2},
     r"faults\[0\]\.steps: a drop fault has no steps"),
    ({"kind": "freeze", "ms": 20, "duration_s": 0.1},
     r"faults\[0\]\.duration_s: a freeze fault has no duration_s; its length is ms"),
    ({"kind": "freeze", "ms": 0}, r"faults\[0\]\.ms: must be > 0"),
    ({"kind": "drop", "topic": "command", "probability": 0.1, "duration_s": 0},
     r"faults\[0\]\.duration_s: must be > 0"),
    ({"kind": "kill", "at_s": 0.1}, r"faults\[0\]\.node: missing \(a kill fault needs it\)"),
    ({"kind": "drop", "topic": "command", "probability": 0.1, "node": "my pd"},
     r"faults\[0\]\.node: expected a ROS node name"),
    ({"topic": "command"}, r"faults\[0\]\.kind: missing \(one of drop, delay, freeze, kill\)"),
    ({"kind": "stall"}, r"faults\[0\]\.kind: expected one of drop, delay, freeze, kill"),
    ("drop", r"faults\[0\]: expected a mapping with kind"),
])
def test_a_malformed_entry_is_refused_naming_its_path(entry: Any, match: str) -> None:
    """Each broken rule of a ``faults:`` entry is a ConfigError naming the entry's key."""
    with pytest.raises(ConfigError, match=match):
        parse_faults([entry], WHERE, duration_s=0.3)


def test_a_faults_value_that_is_not_a_list_is_refused() -> None:
    """``faults: {kind: drop}`` (a mapping, not a list of them) is refused."""
    with pytest.raises(ConfigError, match=r"veloce_p2p_pd\.faults: expected a list"):
        parse_faults({"kind": "drop"}, WHERE, 1.0)


@pytest.mark.parametrize(("option", "match"), [
    ("stall:command", r"unknown fault kind 'stall'.*expected KIND\[:TARGET\].*e\.g\. "
                      r"drop:command:p=0\.1@0\.2\+0\.1"),
    ("drop:command:prob=0.1", r"unknown key 'prob' \(did you mean 'probability'\?\).*"
                              r"expected drop:TOPIC:p=P.*e\.g\. drop:command:p=0\.1"),
    ("drop:command:p", r"expected KEY=VALUE, got 'p'.*expected drop:TOPIC:p=P"),
    ("drop:command:p=0.1@soon", r"expected @AT_S or @AT_S\+DURATION_S after @, got 'soon'"),
    ("drop:command:p=0.1@0.1+", r"after @, got '0\.1\+'"),
    ("drop:command:p=0.1:p=0.2", r"probability given twice"),
    ("drop:command:p=1.5", r"--fault drop:command:p=1\.5: probability: must be <= 1"),
    ("drop:p=0.1", r"topic: missing.*expected drop:TOPIC:p=P"),
    ("delay:state:steps=1.5", r"steps: expected an integer, got 1\.5.*e\.g\. delay:state"),
    ("delay:state:steps=0", r"steps: must be >= 1.*e\.g\. delay:state:steps=3"),
    ("freeze:controller:ms=20@0.1+0.2", r"a freeze fault has no duration_s.*"
                                        r"expected freeze\[:NODE\]:ms=T\[@AT_S\]"),
    ("kill@0.2", r"node: missing.*expected kill:NODE\[@AT_S\], e\.g\. kill:controller@0\.2"),
    ("", r"unknown fault kind ''"),
])
def test_a_malformed_option_says_the_expected_form(option: str, match: str) -> None:
    """A malformed ``--fault`` is a ConfigError naming the option, its problem and the
    expected form with an example."""
    with pytest.raises(ConfigError, match=r"^--fault ") as caught:
        parse_fault_option(option)
    assert caught.match(match)


def test_kill_is_read_but_refused_in_lockstep() -> None:
    """A kill parses, and check_timing refuses it in lockstep saying why; drop, delay and
    freeze pass, and another timing takes the kill."""
    kill = parse_fault_option("kill:controller@0.2")
    others = [parse_fault_option(text) for text in ("drop:command:p=0.1", "freeze:ms=1")]
    check_timing(others, "lockstep")
    with pytest.raises(ConfigError, match=r"^--fault kill:controller@0\.2: kill is a real-time "
                                          r"fault: in lockstep a dead node ends the run"):
        check_timing([*others, kill], "lockstep")
    check_timing([kill], "realtime")


def test_every_fault_passes_in_real_time() -> None:
    """In real time drops, delays (of either topic), freezes and kills all pass."""
    check_timing([parse_fault_option(text) for text in (
        "drop:command:p=0.1", "drop:state:p=0.1", "delay:command:steps=2",
        "delay:state:steps=2", "freeze:ms=1", "kill:controller@0.1")], "realtime")


def test_check_windows_refuses_faults_the_run_cannot_hold() -> None:
    """With the run's duration and period: a start after a shortened run, a window between
    two stamps, a delay as long as the run are refused; a window holding one stamp is not."""
    late = parse_fault_option("drop:command:p=1@0.5")
    with pytest.raises(ConfigError, match=r"--fault drop:command:p=1@0\.5: at_s: 0\.5 s is not "
                                          r"before the end of the run \(duration_s 0\.2 s\)"):
        check_windows([late], duration_s=0.2)
    between = parse_fault_option("drop:command:p=1@0.00005+0.00001")
    with pytest.raises(ConfigError, match=r"holds no control step \(period 100000 ns\)"):
        check_windows([between], 1.0, PERIOD_10KHZ_NS)
    long_delay = parse_fault_option("delay:state:steps=2000")
    with pytest.raises(ConfigError, match=r"steps: a delay of 2000 steps \(0\.2 s\) is not "
                                          r"shorter than the run"):
        check_windows([long_delay], 0.2, PERIOD_10KHZ_NS)
    check_windows([parse_fault_option("freeze:ms=0.1@0.00005")], 1.0, PERIOD_10KHZ_NS)


def test_check_nodes_refuses_a_node_the_run_does_not_have() -> None:
    """A drop names a controller of the run; a kill may also name one of its other nodes."""
    check_nodes([parse_fault_option("drop:state:p=1:node=b"),
                 parse_fault_option("kill:plant@0.1")], ("a", "b"), ("plant",))
    with pytest.raises(ConfigError, match=r"node: no controller named 'plant' \(known: a, b\)"):
        check_nodes([parse_fault_option("freeze:plant:ms=1")], ("a", "b"), ("plant",))


def test_a_seed_is_an_integer_from_zero() -> None:
    """check_seed takes 0 and 7 and refuses -1 and 1.5."""
    from pkm_ros.core.config import InvalidValueError

    assert (check_seed(0), check_seed(7)) == (0, 7)
    for bad in (-1, 1.5):
        with pytest.raises(InvalidValueError):
            check_seed(bad)


# -- windows ------------------------------------------------------------------------------
def test_window_edges_are_exact_in_integer_nanoseconds() -> None:
    """At 10 kHz, at_s = 0.0003 acts from step 3 and a 0.0002 s window ends before step 5;
    [0.0008, 0.0019) s ends before step 19, which floats would take (19 * 1e-4 < 0.0008 +
    0.0011); at 2 kHz [0.3, 0.5) ms holds no stamp (0.5 ms is past its end)."""
    fault = parse_fault_option("drop:command:p=1@0.0003+0.0002")
    assert fault.window_steps(PERIOD_10KHZ_NS) == (3, 5)
    assert fault.window_steps(500_000) == (1, 1)
    assert parse_fault_option("drop:command:p=1@0.0003").window_steps(PERIOD_10KHZ_NS) == (3, None)
    assert 19 * 1e-4 < 0.0008 + 0.0011  # why the steps are found in integer ns
    edge = parse_fault_option("drop:command:p=1@0.0008+0.0011")
    assert edge.window_steps(PERIOD_10KHZ_NS) == (8, 19)
    assert parse_fault_option("freeze:ms=0.25@0.0003").window_steps(PERIOD_10KHZ_NS) == (3, 6)


# -- decisions ------------------------------------------------------------------------------
def test_drop_with_p_zero_changes_nothing() -> None:
    """p = 0 gives every message through, as the very array passed, and records nothing."""
    faults = receiver(parse_fault_option("drop:command:p=0"))
    for k in range(2000):
        value = message(k)
        assert faults.apply(k, value) is value
    assert faults.events == [] and faults.counts() == {0: 0}


def test_drop_with_p_one_holds_every_step_of_its_window_and_only_there() -> None:
    """p = 1 over [0.0003, 0.0007) s at 10 kHz holds steps 3..6 at step 2's message; the
    other steps get their own message."""
    faults = receiver(parse_fault_option("drop:command:p=1@0.0003+0.0004"))
    used = applied(faults, 10)
    expected = np.array([message(k) for k in (0, 1, 2, 2, 2, 2, 2, 7, 8, 9)])
    assert_array_equal(used, expected)
    assert [event.k for event in faults.events] == [3, 4, 5, 6]


def test_a_drop_from_step_zero_holds_zeros_or_the_initial_value() -> None:
    """Before the first message the held value is zeros (a command), or ``initial``."""
    drop = parse_fault_option("drop:state:p=1@0+0.0002")
    assert_array_equal(applied(receiver(drop, topic="state"), 3)[:2], np.zeros((2, 2)))
    start = ReceiverFaults.for_receiver([drop], "state", "controller", PERIOD_10KHZ_NS, 0, 2,
                                        initial=np.array([0.3, 0.4]))
    assert_array_equal(applied(start, 3), [[0.3, 0.4], [0.3, 0.4], message(2)])


def test_delay_uses_the_message_of_step_k_minus_n_and_the_held_value_before() -> None:
    """A 3-step delay from 0 gives zeros at steps 0..2, then step k - 3's message; a delay
    starting at step 5 gives step 2's message there, and after its window step k's."""
    from_start = receiver(parse_fault_option("delay:command:steps=3"))
    used = applied(from_start, 8)
    assert_array_equal(used[:3], np.zeros((3, 2)))
    assert_array_equal(used[3:], [message(k - 3) for k in range(3, 8)])
    later = receiver(parse_fault_option("delay:command:steps=3@0.0005+0.0002"))
    assert_array_equal(decisions(later, 9), [0, 1, 2, 3, 4, 2, 3, 7, 8])
    later = receiver(parse_fault_option("delay:command:steps=3@0.0005+0.0002"))
    assert_array_equal(applied(later, 9)[5:8], [message(2), message(3), message(7)])


def test_freeze_is_a_drop_with_p_one_over_its_milliseconds() -> None:
    """freeze ms = 0.4 at 0.0003 s decides as drop p = 1 over [0.0003, 0.0007) s, and its
    events say freeze."""
    freeze = receiver(parse_fault_option("freeze:controller:ms=0.4@0.0003"))
    drop = receiver(parse_fault_option("drop:command:p=1:node=controller@0.0003+0.0004"))
    frozen = decisions(freeze, 20)
    assert_array_equal(frozen, decisions(drop, 20))
    assert_array_equal(frozen[2:8], [2, HELD, HELD, HELD, HELD, 7])
    assert {event.text for event in freeze.events} == {"freeze controller (command held)"}


def test_the_same_seed_gives_the_same_decisions_and_another_seed_others() -> None:
    """Two receivers of a p = 0.3 drop with seed 11 decide the same over 10_000 steps, bit
    for bit, and equal the generator's draws; seed 12 decides otherwise."""
    drop = parse_fault_option("drop:state:p=0.3")
    one = decisions(receiver(drop, topic="state", seed=11), 10_000)
    two = decisions(receiver(drop, topic="state", seed=11), 10_000)
    assert_array_equal(one, two)
    held = np.random.default_rng([11, 0]).random(10_000) < 0.3
    assert_array_equal(one == HELD, held)
    other = decisions(receiver(drop, topic="state", seed=12), 10_000)
    assert np.count_nonzero(one != other) > 1000


def test_the_drop_fraction_is_its_probability() -> None:
    """p = 0.1 over 100_000 steps drops 0.1 +- 0.005 of them (5 binomial sigmas: 0.00095)."""
    faults = receiver(parse_fault_option("drop:command:p=0.1"))
    dropped = np.count_nonzero(decisions(faults, 100_000) == HELD) / 100_000
    assert_allclose(dropped, 0.1, rtol=0.0, atol=0.005)
    assert faults.counts() == {0: round(dropped * 100_000)}


def test_a_drops_draws_do_not_depend_on_its_window() -> None:
    """A p = 0.5 drop from 0 s, the same from 0.0537 s (step 537, past a draw block) and over
    [0.15, 0.16) s decide the same on every step they share with the first; outside its
    window a drop holds nothing."""
    whole = decisions(receiver(parse_fault_option("drop:command:p=0.5")), 3000)
    later = decisions(receiver(parse_fault_option("drop:command:p=0.5@0.0537")), 3000)
    assert_array_equal(later[:537], np.arange(537))
    assert_array_equal(later[537:], whole[537:])
    window = decisions(receiver(parse_fault_option("drop:command:p=0.5@0.15+0.01")), 3000)
    assert_array_equal(window[1500:1600], whole[1500:1600])
    outside = np.r_[0:1500, 1600:3000]
    assert_array_equal(window[outside], outside)


def test_a_fault_without_node_acts_on_every_controller_at_the_same_steps() -> None:
    """Receivers of controllers a and b draw the same for a node-less drop; a drop naming a
    is not applied to b; a state fault is not applied to commands, nor a kill at all."""
    faults = (parse_fault_option("drop:command:p=0.2"),
              parse_fault_option("delay:command:steps=2:node=a"),
              parse_fault_option("drop:state:p=1"),
              parse_fault_option("kill:a@0.1"))
    a, b = receiver(*faults, node="a"), receiver(*faults, node="b")
    assert (a.fault_indices, b.fault_indices) == ((0, 1), (0,))
    b_drops = decisions(b, 5000) == HELD
    solo = decisions(receiver(faults[0], node="a"), 5000) == HELD
    assert_array_equal(b_drops, solo)
    assert receiver(*faults, topic="state", node="b").fault_indices == (2,)


def test_a_hold_wins_over_a_delay_and_the_longest_delay_over_a_shorter() -> None:
    """Where a p = 1 drop overlaps a delay the value is held; where delays of 2 and 4 steps
    overlap the 4-step one acts; each step records the fault that acted."""
    faults = receiver(parse_fault_option("delay:command:steps=2"),
                      parse_fault_option("drop:command:p=1@0.001+0.0002"),
                      parse_fault_option("delay:command:steps=4@0.002+0.0002"))
    sources = decisions(faults, 25)
    assert_array_equal(sources[8:12], [6, 7, HELD, HELD])
    assert_array_equal(sources[18:23], [16, 17, 16, 17, 20])
    acted = {event.k: event.fault_index for event in faults.events}
    assert (acted[9], acted[10], acted[11], acted[20], acted[21], acted[22]) == (0, 1, 1, 2, 2, 0)
    assert faults.counts() == {0: 21, 1: 2, 2: 2}


def test_events_record_each_acting_step_once() -> None:
    """A p = 1 state drop on steps 2..3 records (k, index, text) at 2 and 3, last_event is the
    step's event or None, and a step decided again records nothing more."""
    faults = receiver(parse_fault_option("drop:command:p=0"),
                      parse_fault_option("drop:state:p=1:node=my_pd@0.0002+0.0002"),
                      topic="state", node="my_pd")
    for k in range(5):
        faults.apply(k, message(k))
        faults.apply(k, message(k))  # a state published again for the same step
        assert (faults.last_event is not None) == (k in (2, 3))
    assert faults.events == [FaultEvent(2, 1, "drop state to my_pd"),
                             FaultEvent(3, 1, "drop state to my_pd")]
    assert faults.counts() == {1: 2}


def test_a_returned_value_is_the_callers_to_keep() -> None:
    """An array returned at a faulty step is not changed by later steps, and a message
    passed is not modified."""
    faults = receiver(parse_fault_option("drop:command:p=1@0.0001+0.0001"))
    faults.apply(0, message(0))
    kept = faults.apply(1, message(1))
    passed = message(2)
    faults.apply(2, passed)
    assert_array_equal(kept, message(0))
    assert_array_equal(passed, message(2))


def test_steps_go_forward_and_a_value_has_its_width() -> None:
    """Deciding a step before the last one, or applying a value of another length, is a
    ValueError."""
    faults = receiver(parse_fault_option("drop:command:p=0.5"))
    faults.decide(5)
    with pytest.raises(ValueError, match="go forward: step 4 after step 5"):
        faults.decide(4)
    with pytest.raises(ValueError, match=r"shape \(3,\), expected \(2,\)"):
        faults.apply(6, np.zeros(3))
