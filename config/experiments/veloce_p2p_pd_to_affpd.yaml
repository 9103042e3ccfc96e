# Not from a seed (issue 16, controller switching): the VELOCE pick-and-place cycle of
# veloce_p2p_pd started under joint PD (seed 004 eq 5) and handed over, 0.2 s into the first
# move, to the adaptive feedforward + PD law (eq 10-11), bumpless: the difference of the two
# commands at the switch step is carried as an offset decaying with bumpless_tau_s
# (pkm_ros/core/controllers/switching.py). AFFPD starts its adaptation at the switch, from its
# own initial estimates. No paper figure: the seed never switches.
name: veloce_p2p_pd_to_affpd
extends: veloce_p2p_pd
controller:
  scheme: pd
  gains: veloce_pd
  switches:
    - at_s: 0.2                  # [s] assumed: mid-way through the first 0.5 s move (seed 004 sec 4.1)
      scheme: affpd
      gains: veloce_affpd
      bumpless: true
      bumpless_tau_s: 0.01       # [s] assumed: 100 steps at 10 kHz, short against the 0.5 s move
