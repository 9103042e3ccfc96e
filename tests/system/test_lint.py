"""The code base is ruff-clean (style rule 5)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_ruff_reports_nothing() -> None:
    """``ruff check`` over both packages, the tests, the scripts and the examples finds no issue."""
    ruff = Path(sys.executable).parent / "ruff"
    targets = [p for p in ("pkm_ros", "pkm_interfaces_py", "tests", "scripts", "examples")
               if (REPO / p).exists()]
    out = subprocess.run([str(ruff), "check", "--output-format", "concise", *targets], cwd=REPO,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
