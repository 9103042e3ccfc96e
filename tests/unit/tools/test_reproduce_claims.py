"""How ``pkm reproduce`` decides a claim from the metrics, and says where a sweep holds."""

from __future__ import annotations

import math

from numpy.testing import assert_allclose

from pkm_ros.tools.reproduce_claims import Claim, decide, holding_range, load_seeds


def claim(**fields: object) -> Claim:
    """A claim of seed 999 with the given fields."""
    return Claim(**{"id": "c", "seed": "999", "text": "t", **fields})  # type: ignore[arg-type]


def test_below_takes_the_worst_component_and_fails_at_the_limit() -> None:
    """``below`` is decided by the largest component: 9 of (2, 9) passes a limit of 10, 10
    does not."""
    metrics = {"a": {"m": {"x": 2.0, "y": 9.0}}}
    verdict = decide(claim(kind="below", experiment="a", metric="m.*", limit=10.0), metrics, {})
    assert verdict.outcome == "PASS"
    assert_allclose(verdict.margin, 0.1, rtol=1e-12)
    metrics["a"]["m"]["y"] = 10.0
    assert decide(claim(kind="below", experiment="a", metric="m.*", limit=10.0),
                  metrics, {}).outcome == "FAIL"


def test_match_is_decided_by_the_component_furthest_from_the_paper() -> None:
    """``match`` compares ours/paper per component: 1.1 and 0.5 against rtol 0.25 fail on the
    0.5."""
    metrics = {"a": {"m": {"x": 1.1, "y": 0.5}}}
    papers = {"a": {"m": {"x": 1.0, "y": 1.0}}}
    verdict = decide(claim(kind="match", experiment="a", metric="m.*", rtol=0.25), metrics,
                     papers)
    assert verdict.outcome == "FAIL"
    assert_allclose(verdict.figure, 0.5, rtol=1e-12)
    assert_allclose(verdict.margin, -0.25, rtol=1e-12)


def test_a_missing_metric_fails_instead_of_passing() -> None:
    """A metric the run does not give is NaN, and a NaN figure never passes."""
    verdict = decide(claim(kind="less", experiment="a", other="b", metric="m"),
                     {"a": {}, "b": {"m": 1.0}}, {})
    assert verdict.outcome == "FAIL" and math.isnan(verdict.figure)


def test_ranking_needs_every_step_to_fall() -> None:
    """``ranking`` passes only when every next value is below the previous one."""
    rank = claim(kind="ranking", experiments=("a", "b", "c"), metric="m")
    assert decide(rank, {"a": {"m": 3.0}, "b": {"m": 2.0}, "c": {"m": 1.0}}, {}).holds
    assert not decide(rank, {"a": {"m": 3.0}, "b": {"m": 1.0}, "c": {"m": 2.0}}, {}).holds


def test_improvement_is_held_to_the_papers_own_improvement() -> None:
    """``improvement``: ours 50 % against the paper's 90 % (from its own two figures) is 40
    points off, outside 5."""
    verdict = decide(claim(kind="improvement", experiment="b", other="a", metric="m",
                           tolerance=5.0),
                     {"a": {"m": 2.0}, "b": {"m": 1.0}}, {"a": {"m": 1.0}, "b": {"m": 0.1}})
    assert_allclose(verdict.figure, 50.0, rtol=1e-12)
    assert verdict.outcome == "FAIL"


def test_holding_range_says_when_a_claim_holds_only_near_its_nominal_value() -> None:
    """A sweep that holds at the nominal value but fails further out is reported so, and a
    refused value is named as refused, not as failing."""
    text = holding_range([(0.1, -0.2), (0.2, 0.3), (0.5, -0.1), (0.9, math.nan)], 0.2)
    assert text.startswith("holds only near the nominal value, at 0.2; fails at 0.1, 0.5")
    assert "refused (not runnable) at 0.9" in text
    assert holding_range([(1.0, 0.1), (2.0, 0.2)], 1.0).startswith("holds at every value")


def test_every_shipped_claim_names_experiments_of_its_seed() -> None:
    """Each claim of claims.yaml is decided by experiments its seed lists (so --seed runs
    them)."""
    for seed, block in load_seeds().items():
        for item in block["claims"]:
            assert set(item.needs()) <= set(block["experiments"]), (seed, item.id)
