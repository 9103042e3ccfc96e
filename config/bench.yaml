# What `pkm bench` measures: per robot, the experiment it runs and the control rates [Hz].
planar2dof:
  experiment: planar_p2p_computed_torque
  rates_hz: [2000, 10000]
