"""``pkm render``: one instant of a recorded run drawn from the bag's /pkm/markers, and its
input refused before anything is written."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from support import one_line_error, pkm

from pkm_ros.bags import open_bag


def listing(root: Path) -> list[str]:
    """Every path below ``root``, sorted."""
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture(scope="module")
def h4_bag(tmp_path_factory: pytest.TempPathFactory, module_ros_domain: int) -> Path:
    """0.3 s of H-4 pressing on its workpiece, recorded (markers at 30 Hz of sim time)."""
    root = tmp_path_factory.mktemp("render")
    out = pkm("run", "h4_ellipse_impedance", "--duration", "0.3", "--bag", "bag", cwd=root)
    assert out.returncode == 0, out.stderr
    return root / "bag"


def test_a_frame_of_the_run_is_drawn_from_its_markers(h4_bag: Path, tmp_path: Path) -> None:
    """``--at 0.25`` draws the last markers at or before it (every 33rd step at 1 kHz: t =
    0.231 s): the H-4's links, its tool and table frames and the workpiece, into a PNG that
    is not blank."""
    out = pkm("render", str(h4_bag), "--at", "0.25", "--out", "frames/h4.png", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == \
        "frames/h4.png: 18 links, 2 frames, 1 obstacles at t = 0.231000 s"
    image = imread(tmp_path / "frames" / "h4.png")
    drawn = np.any(image[..., :3] < 0.5, axis=-1)  # dark pixels: links, axes, text
    assert 0.005 < drawn.mean() < 0.5


def test_without_at_the_last_instant_is_drawn(h4_bag: Path, tmp_path: Path) -> None:
    """The default is the run's last markers (the final step's, t = 0.3 s)."""
    out = pkm("render", str(h4_bag), "--out", "last.png", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("at t = 0.300000 s")


def test_bad_input_is_one_line_and_writes_nothing(h4_bag: Path, tmp_path: Path) -> None:
    """A missing bag, a bag without markers, a negative or NaN --at, and an --out that is not
    an image or sits under a file are each one line, exit 2, with nothing written."""
    (tmp_path / "afile").write_text("")
    bare = tmp_path / "bare"
    with open_bag(bare, "mcap", "none", {}) as writer:
        writer.add_topic("/pkm/encoder_state", "sensor_msgs/msg/JointState")
    before = listing(tmp_path)
    for args, message in [
        (("nobag",), "bag not found: nobag"),
        ((str(bare),), "no /pkm/markers in the bag"),
        ((str(h4_bag), "--at", "-1"), "--at: expected a sim time >= 0 s, got -1.0"),
        ((str(h4_bag), "--at", "nan"), "--at: expected a sim time >= 0 s, got nan"),
        ((str(h4_bag), "--out", "frame.txt"), "--out"),
        ((str(h4_bag), "--out", "afile/frame.png"), "--out"),
    ]:
        out = pkm("render", *args, "--out", "o/f.png", cwd=tmp_path) if "--out" not in args \
            else pkm("render", *args, cwd=tmp_path)
        assert message in one_line_error(out.returncode, out.stderr), args
    assert listing(tmp_path) == before
