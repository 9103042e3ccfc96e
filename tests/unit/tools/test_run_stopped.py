"""``pkm run`` whose graph failed before step 0: the run's reason, not the empty bag's."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from pkm_ros.tools.graph import GraphResult

REASON = "plant: killed by SIGKILL: no output"


def test_a_run_stopped_before_step_0_names_its_cause_and_exits_1(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """A processes run whose plant died before publishing a state (the recorder closed an
    empty bag) ends with exit status 1 and "pkm: run stopped: <the node and its signal>"
    on stderr, the bag named; not exit 2 on "the bag holds no states"."""
    import pkm_ros.tools.graph as graph
    from pkm_ros.bags import open_bag
    from pkm_ros.tools.cli import main

    def plant_died(experiment: Any, bag: Path, **_: Any) -> GraphResult:
        with open_bag(bag):
            pass
        return GraphResult(False, REASON, float("nan"), -1)

    monkeypatch.setattr(graph, "run_processes", plant_died)
    bag = tmp_path / "bag"
    status = main(["run", "planar_p2p_pid", "--layout", "processes", "--duration", "0.01",
                   "--bag", str(bag)])
    err = capsys.readouterr().err
    assert status == 1, err
    assert err.startswith(f"pkm: run stopped: {REASON} (bag written so far: {bag}"), err
