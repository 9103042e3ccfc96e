# What `pkm bench` measures: entry name (the JSON key) -> experiment and control rates [Hz].
planar2dof:
  experiment: planar_p2p_computed_torque
  rates_hz: [2000, 10000]
stewart/cascade_pid:
  experiment: stewart_sine_cascade
  rates_hz: [10000]
stewart/cascade_pid_lag:
  experiment: stewart_sine_cascade_lag
  rates_hz: [10000]
veloce/pd:
  experiment: veloce_p2p_pd
  rates_hz: [10000]
veloce/pid:
  experiment: veloce_p2p_pid
  rates_hz: [10000]
veloce/npd:
  experiment: veloce_p2p_npd
  rates_hz: [10000]
veloce/apd:
  experiment: veloce_p2p_apd
  rates_hz: [10000]
veloce/affpd:
  experiment: veloce_p2p_affpd
  rates_hz: [10000]
arrow/pidff:
  experiment: arrow_pyramid_pidff_pass
  rates_hz: [5000]
h4/inverse_dynamics:
  experiment: h4_sphere_circle_id
  rates_hz: [1000]
