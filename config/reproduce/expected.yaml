# The committed outcome of every claim of claims.yaml, for the full run and for --quick (skipped: --quick does not
# decide it): its outcome, deciding figure and, where its sweep ran, where the claim holds across it. `pkm reproduce`
# compares each (the figure relative 1e-3) with these and exits 1 on a difference; tests/system/test_reproduce.py
# runs --quick against them. Changing an entry is a reviewed edit: say why.
claims:
  stewart_lead_below_nc:
    full:
      outcome: PASS
      figure: 0.334641
      tolerance: ratio < 1
      sweep: "holds only near the nominal value, at 0.2, 0.3; fails at 0.5"
    quick: skipped
  stewart_strict_lag_below_nc:
    full:
      outcome: PASS
      figure: 0.141849
      tolerance: ratio < 1
      sweep: "holds at every value run (0.2, 0.3, 0.5)"
    quick: skipped
  planar_endpoint_within_band:
    full:
      outcome: PASS
      figure: 0.0673867
      tolerance: < 10
      sweep: "holds at every value run ((2, 8.54), (5, 8.54), (7.584, 8.54), (12, 8.54), (7.584, 180), (7.584, 270)); refused (not runnable) at (7.584, 90)"
    quick:
      outcome: PASS
      figure: 0.0673867
      tolerance: < 10
      sweep: "holds at every value run ((2, 8.54), (7.584, 8.54), (12, 8.54), (7.584, 180))"
  planar_settling_table2:
    full:
      outcome: FAIL
      figure: 0
      tolerance: ours/paper within 1 +- 0.25
      sweep: "holds at no value swept; refused (not runnable) at (7.584, 90)"
    quick:
      outcome: FAIL
      figure: 0.0
      tolerance: ours/paper within 1 +- 0.25
      sweep: "holds at no value swept"
  planar_endpoint_table2:
    full:
      outcome: FAIL
      figure: 0.00949405
      tolerance: ours/paper within 1 +- 0.25
      sweep: "holds at no value swept; refused (not runnable) at (7.584, 90)"
    quick:
      outcome: FAIL
      figure: 0.00949405
      tolerance: ours/paper within 1 +- 0.25
      sweep: "holds at no value swept"
  arrow_regularisation_removes_antagonism:
    full:
      outcome: PASS
      figure: 0.000135349
      tolerance: ratio < 0.01
      sweep: "holds at every value run (0.5, 1, 1.5)"
    quick:
      outcome: PASS
      figure: 0.000135423
      tolerance: ratio < 0.01
  arrow_table3_rmset_encoder:
    full:
      outcome: FAIL
      figure: 0.353865
      tolerance: ours/paper within 1 +- 0.5
      sweep: "holds at no value swept"
    quick: skipped
  arrow_table3_rmset_truth:
    full:
      outcome: FAIL
      figure: 20.772
      tolerance: ours/paper within 1 +- 0.5
      sweep: "holds at no value swept"
    quick: skipped
  h4_test1_xw_below_0p4mm:
    full:
      outcome: PASS
      figure: 0.0810726
      tolerance: < 0.4
      sweep: "holds at every value run (0.0136637, 0.0273273, 0.040991)"
    quick: skipped
  h4_test1_orientation_below_0p12deg:
    full:
      outcome: PASS
      figure: 0.0904258
      tolerance: < 0.12
      sweep: "holds only near the nominal value, at 0.0273273, 0.040991; fails at 0.0136637"
    quick: skipped
  h4_test2_ratio_xw:
    full:
      outcome: PASS
      figure: 0.983612
      tolerance: ours/paper within 1 +- 0.2
      sweep: "holds at every value run (20000, 100000, 500000)"
    quick: skipped
  h4_test2_ratio_yw:
    full:
      outcome: FAIL
      figure: 2.21765
      tolerance: ours/paper within 1 +- 0.2
      sweep: "holds at no value swept"
    quick: skipped
  h4_test2_ratio_zw:
    full:
      outcome: PASS
      figure: 0.894256
      tolerance: ours/paper within 1 +- 0.2
      sweep: "holds at every value run (20000, 100000, 500000)"
    quick: skipped
  h4_impedance_presses_less:
    full:
      outcome: FAIL
      figure: 1.89579
      tolerance: ratio < 1
      sweep: "holds at no value swept"
    quick: skipped
  veloce_ranking_rmset:
    full:
      outcome: PASS
      figure: 0.776798
      tolerance: every ratio next/previous < 1
      sweep: "holds at every value run (0.5, 1, 1.25)"
    quick:
      outcome: PASS
      figure: 0.949661
      tolerance: every ratio next/previous < 1
      sweep: "holds at every value run (0.5, 1, 1.25)"
  veloce_ranking_rmser:
    full:
      outcome: PASS
      figure: 0.732869
      tolerance: every ratio next/previous < 1
      sweep: "holds at every value run (0.5, 1, 1.25)"
    quick:
      outcome: PASS
      figure: 0.94726
      tolerance: every ratio next/previous < 1
      sweep: "holds at every value run (0.5, 1, 1.25)"
  veloce_pd_rmset_table2:
    full:
      outcome: FAIL
      figure: 1.65605
      tolerance: ours/paper within 1 +- 0.1
      sweep: "holds at no value swept"
    quick: skipped
  veloce_pd_rmser_table2:
    full:
      outcome: PASS
      figure: 0.988443
      tolerance: ours/paper within 1 +- 0.1
      sweep: "holds at every value run (0.5, 1, 1.25)"
    quick: skipped
  veloce_npd_rmser_table2:
    full:
      outcome: PASS
      figure: 0.987466
      tolerance: ours/paper within 1 +- 0.1
      sweep: "holds at every value run (0.5, 1, 1.25)"
    quick: skipped
  veloce_apd_improvement_table2:
    full:
      outcome: FAIL
      figure: 58.3463
      tolerance: 98.1 +- 5 points
      sweep: "holds at no value swept"
    quick: skipped
  veloce_affpd_improvement_table2:
    full:
      outcome: FAIL
      figure: 96.0393
      tolerance: 48.3 +- 5 points
      sweep: "holds at no value swept"
    quick: skipped
  veloce_payload_affpd_below_apd:
    full:
      outcome: PASS
      figure: 0.00153146
      tolerance: ratio < 1
      sweep: "holds at every value run (0.25, 1, 2, 4)"
    quick:
      outcome: PASS
      figure: 0.003124
      tolerance: ratio < 1
