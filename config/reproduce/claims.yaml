# What `pkm reproduce` runs and checks, per seed (../shared/seeds/README.md says which paper is which).
#
# experiments: name -> {own: the paper's own experiment (scheme, robot, unmodified trajectory: only these are
#   printed beside the paper's figures), quick_duration_s: the shorter run of --quick (absent: the full run)}.
# table: the paper's figures beside ours, {experiment, metric}; the paper's value is the experiment's `paper:` key
#   of the same name (or `paper_key`).
# claims: one sentence each, decided by one figure (pkm_ros/tools/reproduce_claims.py):
#   below:   figure = metric (max over its components for `name.*`); holds if figure < limit
#            (a number, or the paper's figure of `paper_key`); margin = 1 - figure / limit
#   match:   figure = ours / paper (worst component); holds if |figure - 1| <= rtol; margin = rtol - |figure - 1|
#   less:    figure = max over components of metric(experiment) / metric(other); holds if figure < factor
#            (default 1); margin = 1 - figure / factor
#   ranking: figure = max over consecutive experiments of metric(next) / metric(previous); holds if < 1
#   improvement: figure = ours 100 (1 - metric(experiment) / metric(other)) [points]; holds if within `tolerance`
#            points of the paper's improvement from the same two experiments' paper figures
#   quick: false -> skipped by --quick (the shorter window cannot decide it); calibrated / experimental: why
#   sweep: the experiment's main free parameter (reproduce.py `variant` applies it: trajectory.KEY, move_polar,
#          waypoint_scale, robot.PATH with list indices as numbers), values over the stated range; quick_values for
#          --quick (absent: skipped by --quick). A seed's `sweep` is every claim's that has none of its own; each
#          experiment runs once per value for all the claims that sweep it, and a value equal to the experiment's
#          own (nominal) reuses its run. A trajectory whose motion then ends later keeps the nominal rest after it.
# calibrated: experiments whose agreement with the paper was calibrated in (printed "calibrated" wherever their
#   figures stand beside the paper's: here, `pkm compare`, `pkm run`, `pkm report`).
# The expected outcomes are in expected.yaml, beside this file.
calibrated:
  veloce_p2p_pd: "the VELOCE parameter set (notes pkm-parameters.md) was chosen so that PD's RMSE matches Table 2"
  veloce_p2p_pid: "same parameter set, calibrated on PD: agreement with Table 2 is not independent confirmation"
  veloce_p2p_npd: "same parameter set, calibrated on PD: agreement with Table 2 is not independent confirmation"
seeds:
  "000":
    title: "Stewart-Gough platform, cascade PID with and without the eq 50 compensator"
    experiments:
      stewart_sine_cascade: {own: true}
      stewart_sine_cascade_lag: {own: true}
      stewart_sine_cascade_strict_lag: {own: true}
    compensators: >-
      The shipped "lag compensator" (stewart_sine_cascade_lag, T1 = 20 s > T2 = 0.8 s) is a phase lead: its gain
      rises from 1 to T1/T2 = 25 above 1/T1. The seed's words describe a strict lag (T2 > T1);
      stewart_sine_cascade_strict_lag runs one (T1 = 0.1 s, T2 = 0.2 s, assumed). Table 3 is missing from the
      extracted text, so only the claim can be checked.
    sweep:
      parameter: trajectory.frequency_hz
      label: "eq 51 sinusoid frequency [Hz]"
      values: [0.2, 0.3, 0.5]
    table:
      - {experiment: stewart_sine_cascade, metric: "amplitude_error_pct.*"}
      - {experiment: stewart_sine_cascade_lag, metric: "amplitude_error_pct.*"}
      - {experiment: stewart_sine_cascade_strict_lag, metric: "amplitude_error_pct.*"}
    claims:
      - id: stewart_lead_below_nc
        text: "The shipped compensator (a phase lead, T1 > T2) lowers the eq 52 amplitude error below the plain cascade's on every DOF."
        kind: less
        experiment: stewart_sine_cascade_lag
        other: stewart_sine_cascade
        metric: "amplitude_error_pct.*"
        quick: false
      - id: stewart_strict_lag_below_nc
        text: "The seed's strict lag (T2 > T1) lowers the eq 52 amplitude error below the plain cascade's on every DOF."
        kind: less
        experiment: stewart_sine_cascade_strict_lag
        other: stewart_sine_cascade
        metric: "amplitude_error_pct.*"
        quick: false
  "001":
    title: "planar parallel stage, PID computed torque, 70 ms point-to-point move"
    experiments:
      planar_p2p_computed_torque: {own: true}
      planar_p2p_pid: {own: false}
    sweep:
      parameter: move_polar
      label: "move (length mm, direction deg) from (109.5, 73.246) mm"
      values: [[2.0, 8.54], [5.0, 8.54], [7.584, 8.54], [12.0, 8.54], [7.584, 90.0], [7.584, 180.0], [7.584, 270.0]]
      quick_values: [[2.0, 8.54], [7.584, 8.54], [12.0, 8.54], [7.584, 180.0]]
    table:
      - {experiment: planar_p2p_computed_torque, metric: "settling_time_ms.*"}
      - {experiment: planar_p2p_computed_torque, metric: "endpoint_error_um.*"}
    claims:
      - id: planar_endpoint_within_band
        text: "PID computed torque ends the move within the required +-10 um end-point accuracy (section V)."
        kind: below
        experiment: planar_p2p_computed_torque
        metric: "endpoint_error_um.*"
        limit: 10.0
      - id: planar_settling_table2
        text: "The settling time into +-10 um matches Table II (34.4 / 36.8 ms) within 25 %."
        kind: match
        experiment: planar_p2p_computed_torque
        metric: "settling_time_ms.*"
        rtol: 0.25
        experimental: "Table II is measured on the real stage by laser"
      - id: planar_endpoint_table2
        text: "The end-point error matches Table II (1.82 / 2.73 um) within 25 %."
        kind: match
        experiment: planar_p2p_computed_torque
        metric: "endpoint_error_um.*"
        rtol: 0.25
        experimental: "Table II is measured on the real stage by laser"
  "002":
    title: "ARROW, PIDFF with and without regularisation, one finishing pass of the pyramid program"
    experiments:
      arrow_pyramid_pidff_pass: {own: true, quick_duration_s: 1.5}
      arrow_pyramid_pid_noreg_pass: {own: true, quick_duration_s: 1.5}
    sweep:
      parameter: trajectory.feed_override
      label: "feed override on the program's F (1 = as programmed)"
      values: [0.5, 1.0, 1.5]
    table:
      - {experiment: arrow_pyramid_pidff_pass, metric: rmset_c_encoder_m}
      - {experiment: arrow_pyramid_pidff_pass, metric: rmser_c_encoder_deg}
      - {experiment: arrow_pyramid_pidff_pass, metric: rmset_j_m}
      - {experiment: arrow_pyramid_pidff_pass, metric: rmser_j_deg}
      - {experiment: arrow_pyramid_pidff_pass, metric: rmset_c_m, paper_key: rmset_c_encoder_m}
    claims:
      - id: arrow_regularisation_removes_antagonism
        text: "Regularisation (PIDFF) keeps the peak antagonistic slider force below 1 % of the unregularised PID's."
        kind: less
        experiment: arrow_pyramid_pidff_pass
        other: arrow_pyramid_pid_noreg_pass
        metric: peak_antagonistic_force_n
        factor: 0.01
      - id: arrow_table3_rmset_encoder
        text: "PIDFF's RMSET_C from the encoders matches Table 3 (7.06e-6 m) within 50 %."
        kind: match
        experiment: arrow_pyramid_pidff_pass
        metric: rmset_c_encoder_m
        rtol: 0.5
        quick: false
        experimental: "Table 3 is measured on the real ARROW over the whole program; ours is one finishing pass"
      - id: arrow_table3_rmset_truth
        text: "PIDFF's true RMSET_C (plant truth) matches Table 3 (7.06e-6 m) within 50 %."
        kind: match
        experiment: arrow_pyramid_pidff_pass
        metric: rmset_c_m
        paper_key: rmset_c_encoder_m
        rtol: 0.5
        quick: false
        experimental: "Table 3 is measured on the real ARROW over the whole program; ours is one finishing pass"
  "003":
    title: "H-4, inverse dynamics (Test 1) and impedance control against the spherical workpiece (Test 2)"
    experiments:
      h4_sphere_circle_id: {own: true}
      h4_ellipse_impedance: {own: true}
      h4_ellipse_motion_only: {own: false}
    sweep:  # Test 1's; Test 2's claims sweep the workpiece stiffness
      parameter: trajectory.feed_m_s
      label: "Test 1 feed [m/s] (seed 003: 0.0273273)"
      values: [0.0136637, 0.0273273, 0.040991]
    table:
      - {experiment: h4_sphere_circle_id, metric: "max_error_w_mm.xw"}
      - {experiment: h4_sphere_circle_id, metric: max_error_orientation_deg}
      - {experiment: h4_sphere_circle_id, metric: max_error_table_deg}
      - {experiment: h4_ellipse_impedance, metric: "max_deviation_w_mm.*"}
      - {experiment: h4_ellipse_impedance, metric: "max_force_w_n.*"}
      - {experiment: h4_ellipse_impedance, metric: "ratio_motion_n_per_mm.*"}
    claims:
      - id: h4_test1_xw_below_0p4mm
        text: "Test 1: the largest tracking error in Xw is below 0.4 mm."
        kind: below
        experiment: h4_sphere_circle_id
        metric: "max_error_w_mm.xw"
        paper_key: "max_error_w_mm.xw"
        quick: false
        experimental: "seed 003 reports the bound measured on the real H-4"
      - id: h4_test1_orientation_below_0p12deg
        text: "Test 1: the largest tool orientation error is below 0.12 deg."
        kind: below
        experiment: h4_sphere_circle_id
        metric: max_error_orientation_deg
        paper_key: max_error_orientation_deg
        quick: false
        experimental: "seed 003 reports the bound measured on the real H-4"
      - id: h4_test2_ratio_xw
        text: "Test 2: the motion force/deviation ratio in Xw matches the seed's 6.6 N/mm within 20 %."
        kind: match
        experiment: h4_ellipse_impedance
        metric: "ratio_motion_n_per_mm.xw"
        rtol: 0.2
        quick: false
        experimental: "seed 003 Fig. 12-13, measured"
        sweep: &h4_stiffness
          parameter: robot.plant.environment.contacts.0.stiffness.value
          label: "workpiece contact stiffness [N/m] (h4_workpiece.yaml: 1e5, proposed)"
          values: [20000.0, 100000.0, 500000.0]
      - id: h4_test2_ratio_yw
        text: "Test 2: the motion force/deviation ratio in Yw matches the seed's 8.6 N/mm within 20 %."
        kind: match
        experiment: h4_ellipse_impedance
        metric: "ratio_motion_n_per_mm.yw"
        rtol: 0.2
        quick: false
        experimental: "seed 003 Fig. 12-13, measured"
        sweep: *h4_stiffness
      - id: h4_test2_ratio_zw
        text: "Test 2: the motion force/deviation ratio in Zw matches the seed's 20 N/mm within 20 %."
        kind: match
        experiment: h4_ellipse_impedance
        metric: "ratio_motion_n_per_mm.zw"
        rtol: 0.2
        quick: false
        experimental: "seed 003 Fig. 12-13, measured"
        sweep: *h4_stiffness
      - id: h4_impedance_presses_less
        text: "Test 2: impedance control presses on the workpiece with less peak force than motion control alone."
        kind: less
        experiment: h4_ellipse_impedance
        other: h4_ellipse_motion_only
        metric: peak_contact_force_n
        quick: false
        sweep: *h4_stiffness
  "004":
    title: "VELOCE, PD / PID / NPD / APD / AFFPD on 12 point-to-point moves"
    experiments:
      veloce_p2p_pd: {own: true, quick_duration_s: 1.0}
      veloce_p2p_pid: {own: true, quick_duration_s: 1.0}
      veloce_p2p_npd: {own: true, quick_duration_s: 1.0}
      veloce_p2p_apd: {own: true, quick_duration_s: 1.0}
      veloce_p2p_affpd: {own: true, quick_duration_s: 1.0}
      veloce_p2p_apd_payload: {own: false, quick_duration_s: 1.0}
      veloce_p2p_affpd_payload: {own: false, quick_duration_s: 1.0}
    sweep:  # the payload claim sweeps the payload mass instead
      parameter: waypoint_scale
      label: "scale of every move from the home pose (1 = seed 004's waypoints)"
      values: [0.5, 1.0, 1.25]
      quick_values: [0.5, 1.0, 1.25]
    table:
      - {experiment: veloce_p2p_pd, metric: rmse_t_cm}
      - {experiment: veloce_p2p_pid, metric: rmse_t_cm}
      - {experiment: veloce_p2p_npd, metric: rmse_t_cm}
      - {experiment: veloce_p2p_apd, metric: rmse_t_cm}
      - {experiment: veloce_p2p_affpd, metric: rmse_t_cm}
      - {experiment: veloce_p2p_pd, metric: rmse_r_deg}
      - {experiment: veloce_p2p_pid, metric: rmse_r_deg}
      - {experiment: veloce_p2p_npd, metric: rmse_r_deg}
      - {experiment: veloce_p2p_apd, metric: rmse_r_deg}
      - {experiment: veloce_p2p_affpd, metric: rmse_r_deg}
    claims:
      - id: veloce_ranking_rmset
        text: "RMSET falls strictly from PD to PID, NPD, APD and AFFPD (Table 2's ranking)."
        kind: ranking
        experiments: [veloce_p2p_pd, veloce_p2p_pid, veloce_p2p_npd, veloce_p2p_apd, veloce_p2p_affpd]
        metric: rmse_t_cm
      - id: veloce_ranking_rmser
        text: "RMSER falls strictly from PD to PID, NPD, APD and AFFPD (Table 2's ranking)."
        kind: ranking
        experiments: [veloce_p2p_pd, veloce_p2p_pid, veloce_p2p_npd, veloce_p2p_apd, veloce_p2p_affpd]
        metric: rmse_r_deg
      - id: veloce_pd_rmset_table2
        text: "PD's RMSET matches Table 2 (0.0094 cm) within 10 %."
        kind: match
        experiment: veloce_p2p_pd
        metric: rmse_t_cm
        rtol: 0.1
        quick: false
        calibrated: "the VELOCE parameter set (notes pkm-parameters.md) was chosen so that PD matches Table 2"
      - id: veloce_pd_rmser_table2
        text: "PD's RMSER matches Table 2 (0.1309 deg) within 10 %."
        kind: match
        experiment: veloce_p2p_pd
        metric: rmse_r_deg
        rtol: 0.1
        quick: false
        calibrated: "the VELOCE parameter set (notes pkm-parameters.md) was chosen so that PD matches Table 2"
      - id: veloce_npd_rmser_table2
        text: "NPD's RMSER matches Table 2 (0.0147 deg) within 10 %."
        kind: match
        experiment: veloce_p2p_npd
        metric: rmse_r_deg
        rtol: 0.1
        quick: false
        calibrated: "same parameter set, calibrated on PD: not an independent confirmation"
      - id: veloce_apd_improvement_table2
        text: "APD improves RMSET over NPD by Table 2's 98.1 % within 5 points."
        kind: improvement
        experiment: veloce_p2p_apd
        other: veloce_p2p_npd
        metric: rmse_t_cm
        tolerance: 5.0
        quick: false
      - id: veloce_affpd_improvement_table2
        text: "AFFPD improves RMSET over APD by Table 2's 48.3 % within 5 points."
        kind: improvement
        experiment: veloce_p2p_affpd
        other: veloce_p2p_apd
        metric: rmse_t_cm
        tolerance: 5.0
        quick: false
      - id: veloce_payload_affpd_below_apd
        text: "With a 1 kg payload the model does not know, AFFPD's RMSET is below APD's (adaptation; the seed has no payload run)."
        kind: less
        experiment: veloce_p2p_affpd_payload
        other: veloce_p2p_apd_payload
        metric: rmse_t_cm
        sweep:
          parameter: robot.payload.mass.value
          label: "payload mass [kg]"
          values: [0.25, 1.0, 2.0, 4.0]
