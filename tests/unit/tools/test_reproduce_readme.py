"""The README's generated tables: rewritten only between their markers, and equal to what
config/reproduce/expected.yaml commits for the full run."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pkm_ros.core.config import config_dir
from pkm_ros.core.errors import ConfigError
from pkm_ros.tools.reproduce_claims import load_seeds
from pkm_ros.tools.reproduce_readme import (
    BEGIN,
    END,
    expected_rows,
    readme_block,
    readme_tables,
    rewrite_readme,
)

README = Path(__file__).resolve().parents[3] / "README.md"
ROW = {"seed": "001", "id": "c", "text": "t", "outcome": "PASS", "figure": 1.5,
       "tolerance": "< 2", "calibrated": None, "experimental": None}


def test_rewrite_replaces_only_the_text_between_the_markers(tmp_path: Path) -> None:
    """Text before and after the markers, edited by others, is kept byte for byte."""
    path = tmp_path / "README.md"
    path.write_text(f"# top\nkeep me\n{BEGIN}\nold\n{END}\ntail\n")
    rewrite_readme(path, [ROW])
    text = path.read_text()
    assert text.startswith("# top\nkeep me\n") and text.endswith(f"{END}\ntail\n")
    assert "old" not in text and "| `c`: t | **PASS** | 1.5 | < 2 | - |" in text


def test_a_readme_without_its_markers_is_refused(tmp_path: Path) -> None:
    """A README missing the end marker is refused, not rewritten."""
    path = tmp_path / "README.md"
    path.write_text(f"{BEGIN}\n")
    with pytest.raises(ConfigError, match="needs one"):
        rewrite_readme(path, [ROW])
    assert path.read_text() == f"{BEGIN}\n"


def test_the_readme_tables_are_the_committed_full_run() -> None:
    """README.md's generated tables equal the rendering of expected.yaml's full-run outcomes
    (run ``pkm reproduce --readme README.md`` after changing either)."""
    claims = [c for block in load_seeds().values() for c in block["claims"]]
    expected = yaml.safe_load((config_dir() / "reproduce" / "expected.yaml").read_text())
    assert readme_tables(README.read_text()) == readme_block(expected_rows(claims,
                                                                           expected["claims"]))
