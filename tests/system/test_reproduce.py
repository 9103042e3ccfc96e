"""``pkm reproduce``: refuses bad input before writing anything, and its --quick outcomes are
the committed ones (config/reproduce/expected.yaml), the README's tables included."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from numpy.testing import assert_allclose
from support import one_line_error, pkm

from pkm_ros.core.config import config_dir

REPO = Path(__file__).resolve().parents[2]


def listing(root: Path) -> list[str]:
    """Every path below ``root``, sorted."""
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.mark.parametrize("args, message", [
    (("--seed", "007"), "--seed: unknown seed '007'"),
    (("--out", "afile/sub"), "--out"),
    (("--quick", "--readme", "README.md"), "--readme: the README's tables come from a full run"),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path: Path, args: tuple[str, ...],
                                                  message: str) -> None:
    """An unknown seed, an --out under a file, and --readme with --quick are each one line,
    exit 2, before any run, with nothing written."""
    (tmp_path / "afile").write_text("")
    (tmp_path / "README.md").write_text("# r\n")
    before = listing(tmp_path)
    out = pkm("reproduce", *args, cwd=tmp_path, timeout_s=60)
    assert message in one_line_error(out.returncode, out.stderr)
    assert listing(tmp_path) == before


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], float, int]:
    """One ``pkm reproduce --quick`` run: its JSON report, wall time [s] and exit status (its
    time is a figure for the README, measured by the command itself, not asserted here)."""
    out = tmp_path_factory.mktemp("reproduce") / "quick"
    start = time.monotonic()
    done = pkm("reproduce", "--quick", "--out", str(out), cwd=REPO, timeout_s=600)
    wall_s = time.monotonic() - start
    assert (out / "report.md").is_file(), done.stderr
    return json.loads((out / "report.json").read_text()), wall_s, done.returncode


def test_quick_outcomes_are_the_committed_ones(quick_report: tuple[dict[str, Any], float, int]
                                               ) -> None:
    """Every claim --quick decides has the outcome, deciding figure (relative 1e-3) and sweep
    holding range that expected.yaml commits, every claim it skips is committed as skipped,
    and it exits 0."""
    report, _, status = quick_report
    expected = yaml.safe_load((config_dir() / "reproduce" / "expected.yaml").read_text())["claims"]
    decided = {r["id"]: r for s in report["seeds"].values() for r in s["claims"]}
    for claim_id, want in expected.items():
        if want["quick"] == "skipped":
            assert claim_id not in decided, claim_id
            assert any(line.startswith(f"{claim_id}:") for line in report["skipped"]), claim_id
            continue
        row = decided[claim_id]
        assert row["outcome"] == want["quick"]["outcome"], claim_id
        assert not math.isnan(row["figure"] if row["figure"] is not None else math.nan)
        assert_allclose(row["figure"], want["quick"]["figure"], rtol=1e-3, atol=1e-9,
                        err_msg=claim_id)
        assert row["holds"] == want["quick"].get("sweep"), claim_id
    assert set(decided) <= set(expected)
    assert report["differs_from_expected"] == [] and status == 0


def test_quick_writes_the_sweep_and_seed_figures(quick_report: tuple[dict[str, Any], float, int]
                                                 ) -> None:
    """The planar move sweep runs in --quick with a stated holding range and its margin plot."""
    claims = {r["id"]: r for r in quick_report[0]["seeds"]["001"]["claims"]}
    sweep = claims["planar_endpoint_within_band"]["sweep"]
    assert sweep["holds"] and sweep["plot"].endswith(".png")
    assert len(sweep["points"]) == 4
