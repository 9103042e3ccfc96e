"""Figures in the style of the papers, written to PNG (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pkm_ros.core.record import RunRecord


def save_figure(fig: Any, path: Path, title: str | None = None, dpi: int = 110) -> None:
    """Title (if given), lay out and write a matplotlib figure as PNG, creating its folder,
    and release it."""
    import matplotlib.pyplot as plt

    if title is not None:
        fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def p2p_figure(record: RunRecord, target_X: np.ndarray, motion_end_s: float, band_m: float,
               path: Path, title: str) -> None:
    """Seed 001 Fig. 6-14: joint position/velocity tracking, joint errors, end-effector error.

    Joint velocity is the plant's (the stage's encoders give no velocity). End-effector
    error is the truth pose minus the target, with the +-band and the motion's end marked.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_ms = record.t_s * 1e3
    n = len(record.actuator_names)
    fig, axes = plt.subplots(3, n, figsize=(5.5 * n, 10), squeeze=False)
    for i, name in enumerate(record.actuator_names):
        ax = axes[0, i]
        ax.plot(t_ms, record.reference_q[:, i] * 1e3, "--", label="reference")
        ax.plot(t_ms, record.encoder[:, i] * 1e3, label="encoder")
        ax.set(title=f"{name} position tracking", xlabel="t [ms]", ylabel=f"{name} [mm]")
        ax.legend()
        ax = axes[1, i]
        ax.plot(t_ms, record.reference_q_dot[:, i], "--", label="reference")
        ax.plot(t_ms, record.truth_q_dot[:, i], label="plant")
        ax.set(title=f"{name} velocity tracking", xlabel="t [ms]", ylabel=f"{name} rate [m/s]")
        ax.legend()
    ax = axes[2, 0]
    for i, name in enumerate(record.actuator_names):
        ax.plot(t_ms, (record.reference_q[:, i] - record.encoder[:, i]) * 1e6, label=name)
    ax.set(title="joint position error (encoder)", xlabel="t [ms]", ylabel="error [um]")
    ax.legend()
    ax = axes[2, min(1, n - 1)]
    for i, axis in enumerate(record.task_names):
        ax.plot(t_ms, (record.truth_X[:, i] - target_X[i]) * 1e6, label=f"{axis} - {axis}1")
    ax.axhline(band_m * 1e6, color="k", lw=0.8, ls=":")
    ax.axhline(-band_m * 1e6, color="k", lw=0.8, ls=":", label=f"+-{band_m * 1e6:g} um")
    ax.axvline(motion_end_s * 1e3, color="grey", ls="--", label="end of motion")
    ax.set(title="end-effector error to the target (truth)", xlabel="t [ms]",
           ylabel="error [um]", ylim=(-5 * band_m * 1e6, 5 * band_m * 1e6))
    ax.legend()
    save_figure(fig, path, title)


def open_loop_figure(record: RunRecord, displacement_unit: str, displacement_scale: float,
                     velocity_unit: str, command_unit: str, path: Path, title: str) -> None:
    """Open-loop identification run: truth actuator displacements from the start and
    velocities, and the command (held over each period), per actuator over time.

    Args:
        displacement_unit: Unit of the displacement axis (``um`` or ``mrad``).
        displacement_scale: Factor from m or rad to it.
        velocity_unit: Unit of the velocities (``m/s`` or ``rad/s``).
        command_unit: Unit of the command (``N``, ``N m`` or ``V``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_ms = record.t_s * 1e3
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for i, name in enumerate(record.actuator_names):
        axes[0].plot(t_ms, (record.truth_q[:, i] - record.truth_q[0, i]) * displacement_scale,
                     label=name)
        axes[1].plot(t_ms, record.truth_q_dot[:, i], label=name)
        axes[2].plot(t_ms, record.command[:, i], drawstyle="steps-post", label=name)
    axes[0].set(title="actuator displacement from the start (truth)",
                ylabel=f"[{displacement_unit}]")
    axes[1].set(title="actuator velocity (truth)", ylabel=f"[{velocity_unit}]")
    axes[2].set(title="command (open loop)", xlabel="t [ms]", ylabel=f"[{command_unit}]")
    for ax in axes:
        ax.legend()
    save_figure(fig, path, title)
