"""The claims of ``pkm reproduce`` (config/reproduce/claims.yaml) and how each is decided.

A claim is one sentence decided by one figure; its margin is positive where it holds and
negative where it fails, in units of its tolerance (the kinds are in the YAML's header).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pkm_ros.core.config import config_dir
from pkm_ros.core.errors import ConfigError

KINDS = ("below", "match", "less", "ranking", "improvement")


def reproduce_dir() -> Path:
    """config/reproduce: the claims and their expected outcomes."""
    return config_dir() / "reproduce"


@dataclass(frozen=True)
class Claim:
    """One claim of one seed (the fields of claims.yaml)."""

    id: str
    seed: str
    text: str
    kind: str
    metric: str
    experiment: str = ""
    other: str = ""
    experiments: tuple[str, ...] = ()
    limit: float | None = None
    paper_key: str = ""
    rtol: float = 0.0
    factor: float = 1.0
    tolerance: float = 0.0
    quick: bool = True
    calibrated: str = ""
    experimental: str = ""
    sweep: dict[str, Any] = field(default_factory=dict)

    def needs(self) -> tuple[str, ...]:
        """The experiments whose metrics decide the claim."""
        return self.experiments or tuple(e for e in (self.experiment, self.other) if e)


@dataclass(frozen=True)
class Verdict:
    """A claim decided: its figure, the tolerance it is held to, PASS/FAIL and the margin."""

    figure: float
    tolerance: str
    holds: bool
    margin: float

    @property
    def outcome(self) -> str:
        """PASS or FAIL."""
        return "PASS" if self.holds else "FAIL"


def calibrated_experiments() -> dict[str, str]:
    """claims.yaml's ``calibrated``: experiment name -> why its paper agreement is calibrated."""
    data = yaml.safe_load((reproduce_dir() / "claims.yaml").read_text())
    return dict(data.get("calibrated") or {})


def is_experimental(paper: dict[str, Any]) -> bool:
    """The paper's figures were measured on hardware (its ``source`` says experimental)."""
    return "experimental" in str(paper.get("source", "")).lower()


def load_seeds() -> dict[str, dict[str, Any]]:
    """claims.yaml's ``seeds`` mapping, its claims as `Claim`s (under ``claims``); a claim
    without a ``sweep`` of its own takes its seed's.

    Raises:
        ConfigError: A claim of an unknown kind or with an unknown key.
    """
    path = reproduce_dir() / "claims.yaml"
    seeds = yaml.safe_load(path.read_text())["seeds"]
    known = set(Claim.__dataclass_fields__) - {"seed"}
    for seed, block in seeds.items():
        claims = []
        for entry in block.get("claims", []):
            unknown = set(entry) - known
            if unknown or entry.get("kind") not in KINDS:
                raise ConfigError(f"{path.name}: claim {entry.get('id')}: unknown key(s) "
                                  f"{sorted(unknown)} or kind {entry.get('kind')!r}")
            values = {"sweep": block.get("sweep") or {}, **entry,
                      "experiments": tuple(entry.get("experiments", ()))}
            claims.append(Claim(seed=seed, **values))
        block["claims"] = claims
    return seeds


def components(metrics: dict[str, Any], key: str) -> dict[str, float]:
    """``a.b`` -> {"b": metrics[a][b]}; ``a.*`` -> every component of metrics[a]; ``a`` ->
    {"": metrics[a]}. A missing or None component is NaN (a claim it decides fails)."""
    name, _, part = key.partition(".")
    value = metrics.get(name)
    if not part:
        return {"": _number(value)}
    if not isinstance(value, dict):
        return {part: math.nan}
    if part == "*":
        return {axis: _number(v) for axis, v in value.items() if v is not None}
    return {part: _number(value.get(part))}


def _number(value: Any) -> float:
    return float(value) if isinstance(value, int | float) else math.nan


def _worst(values: list[float], high_is_bad: bool = True) -> float:
    if any(math.isnan(v) for v in values) or not values:
        return math.nan
    return max(values) if high_is_bad else min(values)


def decide(claim: Claim, metrics: dict[str, dict[str, Any]],
           papers: dict[str, dict[str, Any]]) -> Verdict:
    """Decide ``claim`` from each experiment's metrics and ``paper:`` figures (a NaN figure,
    e.g. a missing metric, fails)."""
    ours = components(metrics[claim.needs()[0]], claim.metric)
    paper = components(papers.get(claim.needs()[0], {}), claim.paper_key or claim.metric)
    if claim.kind == "below":
        limit = claim.limit if claim.limit is not None else _worst(list(paper.values()))
        figure = _worst(list(ours.values()))
        margin = 1.0 - figure / limit
        return Verdict(figure, f"< {limit:.4g}", figure < limit, margin)
    if claim.kind == "match":
        ratios = [ours[a] / paper[a] if paper.get(a) else math.nan for a in ours]
        # the component furthest from 1 decides
        figure = max(ratios, key=lambda r: abs(r - 1.0)) if ratios else math.nan
        margin = claim.rtol - abs(figure - 1.0)
        return Verdict(figure, f"ours/paper within 1 +- {claim.rtol:g}", margin >= 0.0, margin)
    if claim.kind == "less":
        theirs = components(metrics[claim.other], claim.metric)
        figure = _worst([ours[a] / theirs[a] if theirs.get(a) else math.nan for a in ours])
        margin = 1.0 - figure / claim.factor
        return Verdict(figure, f"ratio < {claim.factor:g}", figure < claim.factor, margin)
    if claim.kind == "ranking":
        values = [components(metrics[e], claim.metric)[""] for e in claim.experiments]
        figure = _worst([b / a for a, b in itertools.pairwise(values)])
        return Verdict(figure, "every ratio next/previous < 1", figure < 1.0, 1.0 - figure)
    # improvement of ``experiment`` over ``other``, ours beside the paper's [points]
    base = components(metrics[claim.other], claim.metric)[""]
    figure = 100.0 * (1.0 - ours[""] / base)
    paper_base = components(papers.get(claim.other, {}), claim.metric)[""]
    expected = 100.0 * (1.0 - paper[""] / paper_base)
    margin = (claim.tolerance - abs(figure - expected)) / claim.tolerance
    return Verdict(figure, f"{expected:.1f} +- {claim.tolerance:g} points", margin >= 0.0,
                   margin)


def holding_range(points: list[tuple[Any, float]], nominal: Any) -> str:
    """Where a swept claim holds, in words: over the whole range, nowhere, or which values
    (``points``: (value, margin) in sweep order, NaN for a value the run refused, e.g. outside
    the workspace; ``nominal``: the value it was tuned at)."""
    holds = [v for v, m in points if m >= 0.0]
    fails = [v for v, m in points if m < 0.0]
    refused = [v for v, m in points if math.isnan(m)]
    tail = f"; refused (not runnable) at {', '.join(_v(v) for v in refused)}" if refused else ""
    if not fails and holds:
        return f"holds at every value run ({', '.join(_v(v) for v in holds)}){tail}"
    if not holds:
        return f"holds at no value swept{tail}"
    near = " only near the nominal value," if any(same_value(v, nominal) for v in holds) else ""
    return (f"holds{near} at {', '.join(_v(v) for v in holds)}; fails at "
            f"{', '.join(_v(v) for v in fails)}{tail}")


def same_value(a: Any, b: Any) -> bool:
    """Two swept values are the same (relative 1e-3 per number: a YAML-typed value and the
    nominal read from the experiment or robot differ in their last digits)."""
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return math.isclose(a, b, rel_tol=1e-3)
    return a == b


def _v(value: Any) -> str:
    if isinstance(value, list):
        return "(" + ", ".join(f"{x:g}" for x in value) + ")"
    return f"{value:g}" if isinstance(value, float) else str(value)
