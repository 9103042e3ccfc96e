# Three-loop cascade PID per motor for the seed 000 Stewart platform (eq 47-49), 10 kHz.
# The seed tuned its 18 loops "by trial and error" and prints no values; these are ours, by
# bandwidth separation (current >> speed >> position, each a decade or more apart), on the
# motor model of config/robots/stewart.yaml (R = 3.6 ohm, L = 0.22 mH, Kt = 0.0117 N*m/A,
# J_eq = J_rotor + J_screw/gamma^2 + leg masses/k^2 = 1.862e-7 kg*m^2; the platform reflects
# only ~2.4e-10 kg*m^2 per motor through the 16:1 gear and the 2 mm lead, so every motor sees
# an almost constant inertia and the six loops decouple).
#   current PI: pole-zero cancellation of the RL circuit, crossover wc = 2 pi 1 kHz (1/10 of
#     the sample rate): Kp3 = L wc, Ki3 = R wc; closed loop ~ wc / (s + wc).
#   speed PI: crossover ws = 2 pi 100 Hz (a decade under wc): Kp2 = J_eq ws / Kt; integral
#     corner a fifth of ws: Ki2 = Kp2 ws / 5 (removes the gravity load's speed droop).
#   position P: Kp1 = 5 1/s, deliberately weak (notes 1.3): the loop is theta/theta_d ~
#     Kp1 / (s + Kp1), i.e. at 0.2 Hz (1.257 rad/s) an amplitude ratio 0.970 (eq-52 error
#     3.0 %) and a phase lag of 14.1 deg -- the lag the compensator of eq 50 is meant to remove.
#     Ki1 = Kd1 = 0: a type-1 loop is enough (the speed loop already integrates the load).
#   No derivative terms (Kd = 0): the encoder backward difference is already the speed; a
#   second difference would only amplify the 1.53 mrad quantization.
# Speed: backward difference of the encoder at 10 kHz, unfiltered (speed_filter_tau_s = 0).
# Limits: |i_d| <= 3.4 A (Table 1 Ia,max), |v_d| <= 48 V (the assumed supply).
scheme: cascade_pid
robot: stewart
gains:
  kp1: 5.0            # [1/s] (rad/s of speed reference per rad of position error)
  ki1: 0.0            # [1/s^2]
  kd1: 0.0            # [-]
  kp2: 0.0100         # [A*s/rad] = 1.862e-7 * 628.3 / 0.0117
  ki2: 1.2566         # [A/rad]   = Kp2 * 628.3 / 5
  kd2: 0.0            # [A*s^2/rad]
  kp3: 1.3823         # [V/A]     = 2.2e-4 * 6283.2
  ki3: 22619.5        # [V/(A*s)] = 3.6 * 6283.2
  kd3: 0.0            # [V*s/A]
  current_limit_a: 3.4     # [A]
  voltage_limit_v: 48.0    # [V]
  speed_filter_tau_s: 0.0  # [s]
