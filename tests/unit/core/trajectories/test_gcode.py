"""G-code to a natural cubic spline at constant feed with constant-jerk starts and stops
(seed 002 section 4, eq 47-54)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad
from scipy.interpolate import CubicSpline

from pkm_ros.core.errors import ConfigError, WorkspaceError
from pkm_ros.core.experiment import load_experiment, with_gcode_program
from pkm_ros.core.robots import load_robot
from pkm_ros.core.trajectories import build_trajectory
from pkm_ros.core.trajectories.feed_profile import FeedBlock, FeedProfile, speed_change
from pkm_ros.core.trajectories.gcode import GcodeTrajectory

VELOCE = load_robot("veloce")
STEWART = load_robot("stewart")
HOME = [0.0, 0.0, -0.70, 0.0]
CONTOUR = """G21 G90
G1 X20 Y0 F3000
X30 Y15 C10
X10 Y30 Z-5
X-20 Y20 F6000
G0 X-10 Y-10 Z0 C0
"""


def mapping(program: str = CONTOUR, **changes: object) -> dict:
    """A VELOCE G-code trajectory mapping (with changes)."""
    return {"type": "gcode", "program": program, "axes": {"X": "x", "Y": "y", "Z": "z",
                                                          "C": "theta_z"},
            "origin": HOME, "acceleration_max_m_s2": 2.0, "jerk_max_m_s3": 50.0,
            "rotary_length_scale_m_per_rad": 0.05, "rapid_feed_m_s": 0.15, **changes}


def build(program: str = CONTOUR, robot=VELOCE, **changes: object) -> GcodeTrajectory:
    """The trajectory of ``mapping``."""
    trajectory = build_trajectory(mapping(program, **changes), robot)
    assert isinstance(trajectory, GcodeTrajectory)
    return trajectory


TRAJECTORY = build()
PERIOD = 1e-4  # [s] VELOCE's 10 kHz


def test_spline_passes_through_every_point_with_zero_end_curvature() -> None:
    """At the arc length of each G-code point the spline is that point (origin + program
    coordinates), and d2X/du2 = 0 at both ends (natural spline, eq 47-50)."""
    tr = TRAJECTORY
    expected = np.array(HOME) + np.array([[0, 0, 0, 0], [0.02, 0, 0, 0],
                                          [0.03, 0.015, 0, math.radians(10)],
                                          [0.01, 0.03, -0.005, math.radians(10)],
                                          [-0.02, 0.02, -0.005, math.radians(10)],
                                          [-0.01, -0.01, 0, 0]])
    assert_allclose(tr.points, expected, rtol=0, atol=1e-15)
    lengths = np.concatenate([[0.0], np.cumsum(tr.piece_length_m)])
    at_points = np.array([tr.curve(float(s))[0, :4] for s in lengths])
    assert_allclose(at_points, expected, rtol=0, atol=1e-12)
    for s in (0.0, tr.length_m):
        rows = tr.curve(s)
        assert_allclose(rows[2], 0.0, rtol=0, atol=1e-12 * np.max(np.abs(rows[1])))


def test_breaks_are_cscvn_centripetal() -> None:
    """u_k+1 - u_k = sqrt(|Q_k+1 - Q_k|), with rotations scaled by rho in Q (eq 49)."""
    tr = TRAJECTORY
    weight = np.array([1.0, 1.0, 1.0, 0.05])
    chords = np.linalg.norm(np.diff(tr.points, axis=0) * weight, axis=1)
    assert_allclose(np.diff(tr.breaks), np.sqrt(chords), rtol=1e-15, atol=0)


def test_arc_length_matches_adaptive_quadrature() -> None:
    """Each piece's length equals scipy's adaptive quad of |Q'(u)| on scipy's own natural
    spline through the points, to 1e-12 of the path."""
    tr = TRAJECTORY
    weight = np.array([1.0, 1.0, 1.0, 0.05])
    tangent = CubicSpline(tr.breaks, tr.points, bc_type="natural").derivative()
    for piece, (u0, u1) in enumerate(zip(tr.breaks[:-1], tr.breaks[1:])):
        exact = quad(lambda u: float(np.linalg.norm(tangent(u) * weight)), u0, u1,
                     epsabs=1e-15, epsrel=1e-13, limit=200)[0]
        assert tr.piece_length_m[piece] == pytest.approx(exact, rel=0, abs=1e-12 * tr.length_m)


def test_constant_feed_samples_are_v_ts_apart() -> None:
    """Where the feed is constant, successive samples every Ts are V Ts apart along the path
    (eq 47-50): the chord equals V Ts to 1e-5 of it (the chord of a curved path is shorter
    than its arc by about kappa^2 (V Ts)^3 / 24)."""
    tr = TRAJECTORY
    weight = np.array([1.0, 1.0, 1.0, 0.05])
    t = np.arange(round(tr.duration_s / PERIOD) + 1) * PERIOD
    states = np.array([tr.profile.state(v) for v in t])
    X = np.array([tr.task_sample(float(v))[0] for v in t])
    cruise = (states[:, 2] == 0.0) & (states[:, 3] == 0.0) & (states[:, 1] > 0.0)
    pairs = cruise[:-1] & cruise[1:]
    chords = np.linalg.norm(np.diff(X, axis=0) * weight, axis=1)[pairs]
    feeds = states[:-1, 1][pairs]
    assert pairs.sum() > 0.8 * len(t)
    assert set(np.round(feeds, 12)) == {0.05, 0.1, 0.15}
    assert_allclose(chords, feeds * PERIOD, rtol=1e-5, atol=0)


def test_path_jerk_and_acceleration_stay_within_their_limits() -> None:
    """d3s/dt3 is +-J or 0 and d2s/dt2 within +-A; s_dot and s_ddot are continuous (their
    steps over dt are bounded by A dt and J dt), rest to rest."""
    profile = TRAJECTORY.profile
    dt = 1e-5
    t = np.arange(-0.01, profile.duration_s + 0.01, dt)
    s, v, a, jerk = np.array([profile.state(float(x)) for x in t]).T
    assert set(np.unique(jerk)) == {-50.0, 0.0, 50.0}
    assert np.max(np.abs(a)) <= 2.0 * (1 + 1e-12)
    assert np.max(np.abs(np.diff(a))) <= 50.0 * dt * (1 + 1e-9)
    assert np.max(np.abs(np.diff(v))) <= 2.0 * dt * (1 + 1e-9)
    assert np.all(np.diff(s) >= 0.0) and np.all(v >= -1e-15)
    assert_allclose([s[0], v[0], a[0], s[-1], v[-1], a[-1]],
                    [0.0, 0.0, 0.0, TRAJECTORY.length_m, 0.0, 0.0], rtol=0, atol=1e-15)


def test_speed_never_exceeds_the_feed_of_the_block_being_run() -> None:
    """A speed-up starts where the faster block begins and a slow-down ends where the slower
    one begins (the F3000 -> F6000 -> G0 -> stop sequence of the contour)."""
    tr = TRAJECTORY
    for x in np.arange(0.0, tr.profile.duration_s, 1e-3):
        s, v, _, _ = tr.profile.state(float(x))
        (block,) = [b for b in tr.profile_blocks if b.s_begin_m <= s <= b.s_end_m][:1]
        assert v <= block.feed_m_s * (1 + 1e-12)


def test_feed_override_scales_every_f_and_leaves_the_rapids() -> None:
    """``feed_override`` multiplies each G1 block's F, as a CNC's feed override knob; G0 moves
    keep ``rapid_feed_m_s``; the blocks keep their lengths."""
    slow = build(feed_override=0.5)
    assert [b.feed_m_s for b in slow.profile_blocks] == pytest.approx(
        [0.5 * 0.05, 0.5 * 0.1, 0.15], rel=1e-15)
    assert [b.feed_m_s for b in TRAJECTORY.profile_blocks] == pytest.approx(
        [0.05, 0.1, 0.15], rel=1e-15)
    assert [(b.s_begin_m, b.s_end_m) for b in slow.profile_blocks] == \
        [(b.s_begin_m, b.s_end_m) for b in TRAJECTORY.profile_blocks]
    assert slow.duration_s > TRAJECTORY.duration_s


def test_profile_duration_is_the_closed_form_of_eq_51_to_53() -> None:
    """One block of length L at feed V lasts L/V + V/A + A/J with a constant-acceleration
    phase (V >= A^2/J), else L/V + 2 sqrt(V/J); a speed change covers (V_a + V_b)/2 of its
    time."""
    A, J, L = 2.0, 50.0, 0.3
    for V in (0.1, 0.05):
        profile = FeedProfile([FeedBlock(0.0, L, V, "t.nc:1", "F")], A, J)
        expected = L / V + (V / A + A / J if V >= A * A / J else 2 * math.sqrt(V / J))
        assert profile.duration_s == pytest.approx(expected, rel=1e-13)
        assert profile.state(profile.duration_s / 2)[1] == pytest.approx(V, rel=1e-13)
    phases, length = speed_change(0.02, 0.12, A, J)
    assert [p[1] for p in phases] == [50.0, 0.0, -50.0]
    assert length == pytest.approx(0.07 * (0.1 / A + A / J), rel=1e-14)


def test_velocity_and_acceleration_match_finite_differences_of_the_pose() -> None:
    """X_dot and X_ddot (chain rule on the spline) equal central differences of X, in every
    phase: speed-up, constant feed, feed change, slow-down."""
    tr = TRAJECTORY
    for t in np.linspace(0.01, tr.duration_s - 0.01, 37):
        X0, X_dot, X_ddot = tr.task_sample(float(t))
        h = 1e-6
        Xp, Xm = tr.task_sample(float(t + h))[0], tr.task_sample(float(t - h))[0]
        assert_allclose(X_dot, (Xp - Xm) / (2 * h), rtol=0, atol=2e-9)
        h = 1e-4
        Xp, Xm = tr.task_sample(float(t + h))[0], tr.task_sample(float(t - h))[0]
        # 2nd difference: truncation h^2 X''''/12 with |jerk| <= J, rounding eps |X| / h^2
        assert_allclose(X_ddot, (Xp - 2 * X0 + Xm) / (h * h), rtol=0, atol=2e-3)


def test_rest_to_rest_from_the_origin_to_the_last_point() -> None:
    """Before start_time_s and after the end the reference is at rest at the origin and at
    the last point; the joint reference is IK of the task reference."""
    tr = build(start_time_s=0.25)
    assert tr.duration_s == pytest.approx(0.25 + tr.profile.duration_s, rel=1e-15)
    for t, pose in ((0.0, tr.points[0]), (0.25, tr.points[0]), (tr.duration_s, tr.points[-1]),
                    (tr.duration_s + 1.0, tr.points[-1])):
        r = tr.sample(t)
        assert_allclose(r.task_position, pose, rtol=0, atol=1e-12)
        assert_allclose(np.concatenate([r.task_velocity, r.velocity]), 0.0, rtol=0, atol=1e-12)
        assert_allclose(r.position, VELOCE.ik(r.task_position), rtol=0, atol=1e-12)
    assert_allclose(tr.start_pose(), HOME, rtol=0, atol=0)


def test_a_rotary_only_move_is_a_valid_path() -> None:
    """``G1 C30`` alone (zero translation chord) has length rho * 30 deg, turns theta_z by
    30 deg at the feed over rho, and leaves x, y, z still."""
    tr = build("G1 C30 F600\n")
    angle = math.radians(30.0)
    assert tr.length_m == pytest.approx(0.05 * angle, rel=1e-13)
    t = np.linspace(0.0, tr.duration_s, 101)
    X = np.array([tr.task_sample(float(v))[0] for v in t])
    assert_allclose(X[:, :3], np.tile(HOME[:3], (101, 1)), rtol=0, atol=1e-15)
    assert_allclose(X[-1, 3], angle, rtol=1e-13)
    peak = max(abs(tr.task_sample(float(v))[1][3]) for v in t)
    assert peak == pytest.approx(0.01 / 0.05, rel=1e-12)  # 600 mm/min over rho [rad/s]


def test_stewart_maps_a_and_c_to_roll_and_yaw() -> None:
    """The same reader drives the 6-DOF Stewart platform: A -> roll, C -> yaw, rotary only."""
    tr = build("G1 A5 C-8 F300\n", robot=STEWART,
               axes={"X": "x", "Y": "y", "Z": "z", "A": "roll", "C": "yaw"},
               origin=[0.0] * 6, rotary_length_scale_m_per_rad=0.1)
    end = tr.sample(tr.duration_s).task_position
    assert_allclose(end, [0, 0, 0, math.radians(5), 0, math.radians(-8)], rtol=0, atol=1e-14)
    tr.validate(PERIOD, tr.duration_s)


def test_a_point_outside_the_workspace_is_refused_naming_its_line() -> None:
    """VELOCE cannot reach 0.8 m off its axis: the error names the program line."""
    with pytest.raises(WorkspaceError, match=r"^trajectory\.program:3: move: .*out of reach"):
        build("G1 X10 F600\nX20\nX800\n")
    with pytest.raises(WorkspaceError, match=r"^trajectory\.origin \(the program zero\)"):
        build(origin=[0.8, 0.0, -0.70, 0.0])


def test_a_spline_leaving_the_workspace_between_points_is_refused() -> None:
    """Stewart's section-4 box is +-20 mm: the points are inside, but the natural spline
    through a sharp zig-zag overshoots it; validate names the line being run."""
    with pytest.raises(WorkspaceError, match=r"^trajectory\.program:2: reference at t = .*"
                                             r"outside the workspace \|y\| <= 0\.02"):
        tr = build("G1 X19 Y19 F300\nX-19 Y19.9\nX-19 Y-19\n", robot=STEWART,
                   axes={"X": "x", "Y": "y"}, origin=[0.0] * 6)
        tr.validate(PERIOD, tr.duration_s)


def test_a_feed_the_actuators_cannot_deliver_is_refused() -> None:
    """Stewart's motors are rated 8200 rpm (859 rad/s, 17 mm/s of leg): F 3000 mm/min along z
    needs more and validate refuses it, naming the line and the rating; F 600 passes."""
    def along_z(feed: int) -> GcodeTrajectory:
        """A 15 mm move along z on Stewart at ``feed`` [mm/min]."""
        return build(f"G1 Z15 F{feed}\n", robot=STEWART, axes={"Z": "z"}, origin=[0.0] * 6)

    fast = along_z(3000)
    with pytest.raises(WorkspaceError, match=r"^trajectory\.program:1: reference at t = .*"
                                             r"above its rated speed 858\.702 \(stewart\.plant"
                                             r"\.ratings\.speed, rad/s\); lower F"):
        fast.validate(PERIOD, fast.duration_s)
    slow = along_z(600)
    slow.validate(PERIOD, slow.duration_s)


@pytest.mark.parametrize(("changes", "message"), [
    ({"jerk_max_m_s3": 0.0}, r"trajectory\.jerk_max_m_s3: must be > 0, got 0\.0"),
    ({"acceleration_max_m_s2": -1.0}, r"trajectory\.acceleration_max_m_s2: must be > 0"),
    ({"acceleration_max_m_s2": float("nan")}, r"trajectory\.acceleration_max_m_s2: must be fin"),
    ({"jerk_max": 50.0}, r"trajectory: unknown key 'jerk_max' \(did you mean 'jerk_max_m_s3'"),
    ({"axes": {"X": "x", "Y": "y", "Z": "z"}},
     r"trajectory\.program:3:9: C: axis not mapped by trajectory\.axes"),
    ({"axes": {"X": "x", "Y": "y", "Z": "z", "C": "x"}}, r"trajectory\.axes\.C: C must map "
                                                          r"to a rotation"),
    ({"axes": {"X": "x", "Y": "x"}}, r"trajectory\.axes\.Y: 'x' is already the image"),
    ({"axes": {"X": "u"}}, r"trajectory\.axes\.X: 'u' is not a task coordinate of veloce"),
    ({"origin": [0.0, 0.0, -0.7]}, r"trajectory\.origin: expected the task pose"),
    ({"rotary_length_scale_m_per_rad": 0.0},
     r"trajectory\.rotary_length_scale_m_per_rad: must be > 0"),
    ({"program": "G1 X1 F0\n"}, r"trajectory\.program:1:7: F: feed must be > 0"),
    ({"feed_override": 0.0}, r"trajectory\.feed_override: must be > 0, got 0\.0"),
])
def test_bad_settings_name_their_field(changes: dict, message: str) -> None:
    """Every limit, mapping and program field is checked with a one-line message."""
    with pytest.raises(ConfigError, match=message):
        build_trajectory(mapping(**changes), VELOCE)


def test_rotary_scale_and_rapid_feed_are_required_only_when_used() -> None:
    """A program with C needs rotary_length_scale_m_per_rad, one with G0 rapid_feed_m_s."""
    data = mapping()
    del data["rotary_length_scale_m_per_rad"]
    with pytest.raises(ConfigError, match=r"rotary_length_scale_m_per_rad: missing \(the "
                                          r"program moves a rotary axis"):
        build_trajectory(data, VELOCE)
    data = mapping()
    del data["rapid_feed_m_s"]
    with pytest.raises(ConfigError, match=r"rapid_feed_m_s: missing \(the program has G0"):
        build_trajectory(data, VELOCE)
    data = mapping("G1 X10 F600\n")
    del data["rapid_feed_m_s"], data["rotary_length_scale_m_per_rad"]
    assert build_trajectory(data, VELOCE).length_m == pytest.approx(0.01, rel=1e-13)


@pytest.mark.parametrize(("program", "message"), [
    ("G1 X10 F600\nX10\n", r"trajectory\.program:2: move: zero-length move"),
    ("G1 X10 F600\nX0\n", r"trajectory\.program:1: move: the spline into this point nearly "
                          r"stops \(the path reverses"),
    ("G1 X2 F6000\n", r"trajectory\.program:1: F: this stretch of path at 6000 mm/min is 2 mm "
                      r"long, but reaching and leaving that speed needs 9 mm"),
])
def test_paths_constant_feed_cannot_follow_are_refused(program: str, message: str) -> None:
    """A repeated point, a reversal (a cusp of the spline) and a stretch too short to reach
    its feed are refused before any node starts."""
    with pytest.raises(ConfigError, match=message):
        build(program)


def test_the_experiment_embeds_the_program_and_gcode_swaps_it(tmp_path: Path) -> None:
    """load_experiment puts the file's text in ``program`` (so a bag is self-contained);
    with_gcode_program writes an experiment running another file that loads from disk."""
    experiment = load_experiment("veloce_gcode_npd")
    own = Path(experiment.trajectory["file"])
    assert experiment.trajectory["program"] == \
        (Path(__file__).resolve().parents[4] / "config" / own).read_text(encoding="utf-8")
    other = tmp_path / "other.nc"
    other.write_text("G1 X10 Y5 F1200\n", encoding="utf-8")
    variant = with_gcode_program(experiment, other, tmp_path)
    assert variant.source == tmp_path / "veloce_gcode_npd.yaml"
    reloaded = load_experiment(variant.source)
    assert reloaded.trajectory["file"] == str(other.resolve())
    assert reloaded.trajectory["program"] == "G1 X10 Y5 F1200\n"
    assert reloaded.trajectory["jerk_max_m_s3"] == experiment.trajectory["jerk_max_m_s3"]
    assert (reloaded.name, reloaded.scheme, reloaded.gains) == \
        (experiment.name, experiment.scheme, experiment.gains)
    other.unlink()  # the program travels with the experiment, not with the file
    trajectory = build_trajectory(reloaded.trajectory, VELOCE)
    assert trajectory.length_m == pytest.approx(math.hypot(0.010, 0.005), rel=1e-13)
    with pytest.raises(ConfigError, match=r"^--gcode: experiment veloce_p2p_npd has trajectory "
                                          r"type 'p2p_quintic'"):
        with_gcode_program(load_experiment("veloce_p2p_npd"), other, tmp_path)
