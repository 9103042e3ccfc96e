"""PID with computed feedforward of seed 002 without regularisation (R_m = I), the baseline
the paper's regularisation (section 3.2) is measured against:

    G_I(k) = G_I(k-1) + K_I Ts (e(k) + K_AWP (G_sat(k-1) - G(k-1)))               (35, 45)
    G(k)   = K_P e(k) + G_I(k) + K_D (e(k) - e(k-1)) / Ts + G_ff(k)               (46, R_m = I)

i.e. `pidff` with R_m = I: our ``pid`` (eq 35, 45) plus the task-space feedforward of eq 22 and
24. On a redundant robot whose geometry differs from the model, the part of e in the null space
of J_m^T cannot be driven to zero, so the integral winds up there until the actuators saturate
against each other (section 3.2.1). The internal states are `pidff`'s (their null-space norms,
measured with R_m at the desired pose).
"""

from __future__ import annotations

from pkm_ros.core.controllers.pidff import PidffController


class PidNoregController(PidffController):
    """`pidff` with R_m = I (no regularisation)."""

    scheme = "pid_noreg"
    regularised = False


CONTROLLER = PidNoregController
