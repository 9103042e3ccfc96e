"""Stability of a sampled PID loop around a double integrator.

Under computed torque (or any exact inertia feedforward) each joint's error behaves as
q_ddot = u. With zero-order hold at Ts, a backward-difference velocity, a rectangular
integral and ``delay_steps`` samples of command delay, the loop is linear; its spectral
radius tells whether the gains are stable as implemented (not only in continuous time).
"""

from __future__ import annotations

import numpy as np


def pid_double_integrator_radius(kp: float, ki: float, kd: float, period_s: float,
                                 delay_steps: int = 0) -> float:
    """Largest closed-loop eigenvalue modulus of the sampled PID + double integrator.

    Args:
        kp: Proportional gain [1/s^2].
        ki: Integral gain [1/s^3].
        kd: Derivative gain [1/s].
        period_s: Sample period Ts [s].
        delay_steps: Command delay in samples.

    Returns:
        Spectral radius; the loop is stable when it is < 1.
    """
    ts = period_s
    n = 4 + delay_steps  # state: q, q_dot, q_prev, integral, queued commands
    A = np.zeros((n, n))
    # Control law in terms of the state at step k (regulation to zero):
    # u_k = -(kp q + kd (q - q_prev)/ts + ki (integral + ts q)).
    law = np.zeros(n)
    law[0] = -(kp + kd / ts + ki * ts)
    law[2] = kd / ts
    law[3] = -ki
    applied = law if delay_steps == 0 else np.eye(n)[n - 1]
    A[0, 0], A[0, 1] = 1.0, ts
    A[1, 1] = 1.0
    A[0] += 0.5 * ts * ts * applied
    A[1] += ts * applied
    A[2, 0] = 1.0
    A[3, 3], A[3, 0] = 1.0, ts
    if delay_steps > 0:
        # queue: slot 4 receives the new command, the last slot is applied next.
        A[4] = law
        for slot in range(5, n):
            A[slot, slot - 1] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(A))))
