"""``pkm reproduce``: every seed's experiments run in the core layout, each claim decided.

Writes ``report.md`` (per seed: the paper's table beside ours, the claims with PASS / FAIL
and their deciding figures, the robustness sweeps and the figures), ``report.json`` (every
figure) and the PNGs it links. ``--quick`` shortens the runs that config/reproduce/claims.yaml
gives a ``quick_duration_s`` and skips the claims and sweeps the shorter window cannot decide,
listing them. Each outcome is compared with config/reproduce/expected.yaml.
"""

from __future__ import annotations

import contextlib
import copy
import json
import math
import sys
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import yaml

from pkm_ros.core.capabilities import ComparisonFigureMetricSet
from pkm_ros.core.config import resolve
from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.core.experiment import Experiment, load_experiment
from pkm_ros.core.metrics import experiment_metrics, experiment_plot, metric_set
from pkm_ros.core.robots import load_robot, robot_data
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.tools.report import flatten
from pkm_ros.tools.reproduce_claims import (
    Claim,
    Verdict,
    decide,
    holding_range,
    load_seeds,
    reproduce_dir,
    same_value,
)
from pkm_ros.tools.reproduce_readme import (
    claim_row,
    render_seed_markdown,
    rewrite_readme,
    sweep_holds,
)
from pkm_ros.tools.run import Execution, execute


@dataclass
class Ran:
    """One experiment run for the report: its metrics, and the run for the figures."""

    experiment: Experiment
    metrics: dict[str, Any]
    execution: Execution
    shortened: bool


def expected_outcomes() -> dict[str, dict[str, Any]]:
    """config/reproduce/expected.yaml: claim id -> {full: {...}, quick: {...} or skipped}."""
    return yaml.safe_load((reproduce_dir() / "expected.yaml").read_text())["claims"]


class Reporter:
    """Progress lines on a terminal (stderr), nothing when it is piped."""

    def __init__(self, total: int) -> None:
        self.total, self.done = total, 0
        self.enabled = sys.stderr.isatty()

    def step(self, what: str) -> None:
        """Announce the next run."""
        self.done += 1
        if self.enabled:
            print(f"[{self.done}/{self.total}] {what}", file=sys.stderr, flush=True)


def _run(experiment: Experiment, reporter: Reporter, what: str) -> Ran:
    reporter.step(f"{what}: {experiment.name}, {experiment.duration_s:g} s simulated")
    done = execute(experiment, "core")
    if not done.ok:
        raise ConfigError(f"reproduce: {experiment.name} stopped: {done.message}")
    metrics = experiment_metrics(experiment, done.run.trajectory, done.record)
    return Ran(experiment, metrics, done, False)


def variant(experiment: Experiment, parameter: str, value: Any, workdir: Path) -> Experiment:
    """``experiment`` with its swept ``parameter`` set to ``value``.

    ``trajectory.KEY`` replaces a trajectory field; ``move_polar`` moves the second waypoint
    to (length [mm], direction [deg]) from the first; ``waypoint_scale`` scales every
    waypoint's offset from the first [1]; ``robot.A.B...`` (a list index as a number) writes a
    robot YAML that ``extends`` the experiment's robot with that one value changed. A
    trajectory whose motion ends later or sooner keeps the nominal run's rest after it.
    """
    label = json.dumps(value).replace(" ", "")
    name = f"{experiment.name}@{label}"
    if parameter.startswith("robot."):
        keys = [int(k) if k.isdigit() else k for k in parameter.split(".")[1:]]
        data = robot_data(resolve("robots", experiment.robot))
        section = copy.deepcopy(data.get(keys[0]))
        if len(keys) == 1:
            section = value
        else:
            _set(section, keys[1:], value, parameter)
        path = workdir / f"{Path(experiment.robot).stem}_{abs(hash(label)):x}.yaml"
        path.write_text(yaml.safe_dump({"name": path.stem, "extends": experiment.robot,
                                        keys[0]: section}))
        return replace(experiment, name=name, robot=str(path))
    if parameter.startswith("trajectory."):
        trajectory = {**experiment.trajectory, parameter.split(".", 1)[1]: value}
    elif parameter == "move_polar":
        (x0, y0), (length_mm, angle_deg) = experiment.trajectory["waypoints"][0], value
        end = [x0 + 1e-3 * length_mm * math.cos(math.radians(angle_deg)),
               y0 + 1e-3 * length_mm * math.sin(math.radians(angle_deg))]
        trajectory = {**experiment.trajectory,
                      "waypoints": [experiment.trajectory["waypoints"][0], end]}
    elif parameter == "waypoint_scale":
        first, *rest = (list(map(float, w)) for w in experiment.trajectory["waypoints"])
        trajectory = {**experiment.trajectory, "waypoints": [first, *(
            [a + value * (b - a) for a, b in zip(first, w)] for w in rest)]}
    else:
        raise ConfigError(f"claims.yaml: unknown sweep parameter '{parameter}'")
    robot = load_robot(experiment.robot)
    lasts_s = (build_trajectory(trajectory, robot).duration_s -
               build_trajectory(experiment.trajectory, robot).duration_s)
    return replace(experiment, name=name, trajectory=trajectory,
                   duration_s=experiment.duration_s + lasts_s)


def _set(node: Any, keys: list[Any], value: Any, parameter: str) -> None:
    for key in keys[:-1]:
        node = _child(node, key, parameter)
    _child(node, keys[-1], parameter)
    node[keys[-1]] = value


def _child(node: Any, key: Any, parameter: str) -> Any:
    try:
        return node[key]
    except (KeyError, IndexError, TypeError):
        raise ConfigError(f"claims.yaml: sweep parameter '{parameter}': no '{key}' in the "
                          "robot") from None


def _nominal(experiment: Experiment, parameter: str) -> Any:
    """The swept parameter's value in the claim's own run (None: the robot does not set it)."""
    if parameter.startswith("trajectory."):
        key = parameter.split(".", 1)[1]
        if key in experiment.trajectory:
            return experiment.trajectory[key]
        # a key the experiment leaves at its default: the built trajectory's setting
        built = build_trajectory(experiment.trajectory, load_robot(experiment.robot))
        return getattr(getattr(built, "config", None), key, None)
    if parameter == "move_polar":
        (x0, y0), (x1, y1) = experiment.trajectory["waypoints"][:2]
        return [1e3 * math.hypot(x1 - x0, y1 - y0), math.degrees(math.atan2(y1 - y0, x1 - x0))]
    if parameter == "waypoint_scale":
        return 1.0
    node: Any = robot_data(resolve("robots", experiment.robot))
    for key in (int(k) if k.isdigit() else k for k in parameter.split(".")[1:]):
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            return None
    if isinstance(node, str):  # PyYAML (YAML 1.1) reads 1.0e5, an unsigned exponent, as text
        with contextlib.suppress(ValueError):
            return float(node)
    return node


def plan(seeds: dict[str, dict[str, Any]], selected: list[str], quick: bool
         ) -> tuple[dict[str, list[str]], dict[str, list[Claim]], list[str]]:
    """Per seed the experiments to run and the claims to decide; the skipped claims/sweeps."""
    runs: dict[str, list[str]] = {}
    decided: dict[str, list[Claim]] = {}
    skipped: list[str] = []
    for seed in selected:
        block = seeds[seed]
        claims = [c for c in block["claims"] if c.quick or not quick]
        skipped += [f"{c.id}: the --quick window cannot decide it" for c in block["claims"]
                    if c not in claims]
        if quick:
            skipped += [f"{c.id} sweep over {c.sweep['label']}: full run only"
                        for c in claims if c.sweep and "quick_values" not in c.sweep]
        needed = {e for c in claims for e in c.needs()}
        runs[seed] = [e for e in block["experiments"] if not quick or e in needed]
        decided[seed] = claims
    return runs, decided, skipped


def reproduce(selected: list[str], quick: bool, out: Path, readme: Path | None = None) -> int:
    """Run, decide, write the report (and the README's tables); 0 when every outcome is the
    expected one, 1 otherwise."""
    seeds = load_seeds()
    expected = expected_outcomes()
    runs, decided, skipped = plan(seeds, selected, quick)
    reporter = Reporter(sum(len(r) for r in runs.values()) + _sweep_runs(decided, quick))
    mode = "quick" if quick else "full"
    report: dict[str, Any] = {"mode": mode, "seeds": {}, "skipped": skipped}
    differs: list[str] = []
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="pkm-reproduce-") as workdir:
        for seed in selected:
            block = seeds[seed]
            ran: dict[str, Ran] = {}
            for name in runs[seed]:
                experiment = load_experiment(name)
                quick_s = block["experiments"][name].get("quick_duration_s")
                if quick and quick_s is not None:
                    experiment = experiment.with_overrides(duration_s=quick_s)
                ran[name] = _run(experiment, reporter, f"seed {seed}")
                ran[name].shortened = quick and quick_s is not None
            section = _seed_section(seed, block, ran, decided[seed], quick, Path(workdir),
                                    reporter, out)
            for row in section["claims"]:
                want = expected.get(row["id"], {}).get(mode)
                row["expected"] = want
                if not _agrees(row, want):
                    differs.append(f"{row['id']}: {row['outcome']} {row['figure']:.4g}"
                                   + (f", sweep {row['holds']}" if row["holds"] else "")
                                   + f", expected {want}")
            report["seeds"][seed] = section
    report["differs_from_expected"] = differs
    (out / "report.json").write_text(json.dumps(report, indent=2, default=_json) + "\n")
    (out / "report.md").write_text(_markdown(report))
    for seed, section in report["seeds"].items():
        for row in section["claims"]:
            print(f"{row['outcome']}  {seed} {row['id']}: {row['figure']:.4g} "
                  f"({row['tolerance']}){_marks(row)}")
    for line in skipped:
        print(f"skipped: {line}")
    for line in differs:
        print(f"differs from config/reproduce/expected.yaml: {line}")
    print(f"report: {out / 'report.md'} ({mode})")
    if readme is not None:
        rewrite_readme(readme, [r for s in report["seeds"].values() for r in s["claims"]])
        print(f"README tables rewritten: {readme}")
    return 1 if differs else 0


def _sweep_runs(decided: dict[str, list[Claim]], quick: bool) -> int:
    """How many runs the sweeps add (each experiment at each value off its nominal, once)."""
    keys = set()
    for seed, claims in decided.items():
        for claim in claims:
            for value in claim.sweep.get("quick_values" if quick else "values", []):
                keys |= {(seed, name, claim.sweep["parameter"], json.dumps(value))
                         for name in claim.needs() if not same_value(
                             value, _nominal(load_experiment(name), claim.sweep["parameter"]))}
    return len(keys)


def _agrees(row: dict[str, Any], want: dict[str, Any] | None) -> bool:
    """The outcome, the deciding figure (relative 1e-3) and where the sweep holds are the
    committed ones."""
    if not isinstance(want, dict) or want.get("outcome") != row["outcome"] or \
            want.get("sweep") != row["holds"]:
        return False
    figure, expected = row["figure"], want.get("figure")
    if expected is None or math.isnan(figure):
        return expected is None and math.isnan(figure)
    return math.isclose(figure, float(expected), rel_tol=1e-3, abs_tol=1e-9)


def _marks(row: dict[str, Any]) -> str:
    marks = [f"calibrated: {row['calibrated']}"] if row.get("calibrated") else []
    marks += [f"experimental: {row['experimental']}"] if row.get("experimental") else []
    return f" [{'; '.join(marks)}]" if marks else ""


def _json(value: Any) -> Any:
    return None if isinstance(value, float) and math.isnan(value) else str(value)


def _seed_section(seed: str, block: dict[str, Any], ran: dict[str, Ran], claims: list[Claim],
                  quick: bool, workdir: Path, reporter: Reporter, out: Path) -> dict[str, Any]:
    """The JSON of one seed: its table, its claims (with their sweeps) and its figures."""
    metrics = {n: r.metrics for n, r in ran.items()}
    papers = {n: r.experiment.paper for n, r in ran.items()}
    table = []
    for row in block.get("table", []):
        if row["experiment"] not in ran:
            continue
        r = ran[row["experiment"]]
        own = block["experiments"][row["experiment"]].get("own", False) and not r.shortened
        ours = flatten(r.metrics)
        theirs = flatten(r.experiment.paper)
        prefix, star = row["metric"].removesuffix("*"), row["metric"].endswith("*")
        for key in [k for k in ours if (k.startswith(prefix) if star else k == row["metric"])]:
            paper_key = row.get("paper_key", key)
            table.append({"experiment": r.experiment.name, "metric": key, "ours": ours[key],
                          "paper": theirs.get(paper_key) if own else None,
                          "paper_withheld": None if own else (
                              f"shortened to {r.experiment.duration_s:g} s" if r.shortened
                              else "not the paper's own experiment")})
    rows = []
    cache: dict[tuple[str, str, str], Ran | str] = {}
    for claim in claims:
        verdict = decide(claim, metrics, papers)
        row = claim_row(claim, verdict)
        if claim.sweep:
            row["sweep"] = _sweep(claim, ran, quick, workdir, reporter, out, cache)
        row["sweep_label"], row["holds"] = claim.sweep.get("label"), sweep_holds(row)
        rows.append(row)
    return {"title": block["title"], "compensators": block.get("compensators"),
            "experiments": {n: {"duration_s": r.experiment.duration_s, "shortened": r.shortened,
                                "wall_s": r.execution.wall_s, "metrics": r.metrics}
                            for n, r in ran.items()},
            "table": table, "claims": rows, "figures": _figures(seed, ran, out)}


def _sweep(claim: Claim, ran: dict[str, Ran], quick: bool, workdir: Path, reporter: Reporter,
           out: Path, cache: dict[tuple[str, str, str], Ran | str]) -> dict[str, Any] | None:
    """Run the claim's experiments at every swept value (each run once for all the claims
    that sweep it: ``cache``, by experiment, parameter and value); its margin and where it
    holds."""
    values = claim.sweep.get("quick_values" if quick else "values")
    if values is None:
        return None
    parameter = claim.sweep["parameter"]
    nominal = _nominal(ran[claim.needs()[0]].experiment, parameter)
    points: list[dict[str, Any]] = []
    for value in values:
        metrics, papers = {}, {}
        for name in claim.needs():
            base = ran[name].experiment
            if same_value(value, _nominal(base, parameter)):
                metrics[name], papers[name] = ran[name].metrics, base.paper
                continue
            key = (name, parameter, json.dumps(value))
            if key not in cache:
                try:
                    cache[key] = _run(variant(base, parameter, value, workdir), reporter,
                                      f"sweep {claim.sweep['label']}")
                except PkmError as error:  # e.g. a move leaving the workspace
                    cache[key] = str(error)
            done = cache[key]
            if isinstance(done, str):
                points.append({"value": value, "margin": math.nan, "figure": math.nan,
                               "refused": done})
                break
            metrics[name], papers[name] = done.metrics, base.paper
        else:
            verdict: Verdict = decide(claim, metrics, papers)
            points.append({"value": value, "margin": verdict.margin, "figure": verdict.figure})
    where = holding_range([(p["value"], p["margin"]) for p in points], nominal)
    plot = out / f"sweep_{claim.id}.png"
    _margin_plot(claim, points, nominal, plot)
    return {"parameter": parameter, "label": claim.sweep["label"], "nominal": nominal,
            "points": points, "holds": where, "plot": plot.name}


def _margin_plot(claim: Claim, points: list[dict[str, Any]], nominal: Any, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pkm_ros.core.plots import save_figure

    labels = [json.dumps(p["value"]) for p in points]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(range(len(points)), [p["margin"] for p in points], "o-")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(range(len(points)), labels, rotation=30, fontsize=8)
    ax.set_xlabel(claim.sweep["label"] + (f" (nominal {json.dumps(nominal)})" if nominal
                                          is not None else ""))
    ax.set_ylabel("margin (> 0: holds)")
    save_figure(fig, path, f"{claim.id}: margin across the sweep")


def _figures(seed: str, ran: dict[str, Ran], out: Path) -> list[str]:
    """The paper-style figures of the seed's runs: one per metric set (its comparison figure
    where it has one, else the first run's own figure)."""
    groups: dict[str, list[Ran]] = {}
    for r in ran.values():
        groups.setdefault(r.experiment.metrics.get("kind", "p2p"), []).append(r)
    names = []
    for kind, members in groups.items():
        path = out / f"seed_{seed}_{kind}.png"
        module = metric_set(members[0].experiment)
        if isinstance(module, ComparisonFigureMetricSet) and len(members) > 1:
            module.compare_plot([m.experiment for m in members],
                                [m.execution for m in members], path)
        else:
            first = members[0]
            experiment_plot(first.experiment, first.execution.run.trajectory,
                            first.execution.record, path)
        names.append(path.name)
    return names


def _markdown(report: dict[str, Any]) -> str:
    lines = [f"# pkm reproduce ({report['mode']} run)", ""]
    if report["differs_from_expected"]:
        lines += ["**Outcomes that differ from config/reproduce/expected.yaml:**", ""]
        lines += [f"- {d}" for d in report["differs_from_expected"]] + [""]
    for seed, section in report["seeds"].items():
        lines += render_seed_markdown(seed, section)
    if report["skipped"]:
        lines += ["## Skipped", ""] + [f"- {s}" for s in report["skipped"]] + [""]
    return "\n".join(lines)
