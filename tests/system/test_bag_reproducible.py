"""A bag re-recorded from the same experiment is the committed one, byte for byte: nothing
recorded depends on wall-clock time (the plant's end-of-run summary holds sim-time figures
only; the reference bags are recorded without the periodic flush, which closes chunks on the
wall clock) and the kernels are pinned (`pkm_ros.pin_kernels`)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("name", "steps"), [("planar_p2p_pid", 100),
                                            ("veloce_p2p_affpd", 50),
                                            ("h4_ellipse_impedance", 100)])
def test_a_re_recorded_reference_bag_is_byte_identical(tmp_path: Path, ros_domain: int,
                                                       name: str, steps: int) -> None:
    """`scripts/refresh_reference_bags.py NAME --steps N --out TMP` (the composed graph, the
    committed bag's number of steps): the MCAP file and metadata.yaml equal the committed
    ones, also for a recording that lasts longer than one flush period (the H-4's, about 3 s:
    with the recorder's periodic flush its chunk boundaries followed the wall clock)."""
    out = tmp_path / "bags"
    done = subprocess.run([sys.executable, str(REPO / "scripts" / "refresh_reference_bags.py"),
                           name, "--steps", str(steps), "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    for file in sorted((REPO / "bags" / name).iterdir()):
        assert (out / name / file.name).read_bytes() == file.read_bytes(), file.name
