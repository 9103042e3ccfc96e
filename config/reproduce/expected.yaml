# The committed outcome of every claim of claims.yaml, for the full run and for --quick (skipped: --quick does not
# decide it). `pkm reproduce` compares each outcome and deciding figure (relative 1e-3) with these and exits 1 on a
# difference; tests/system/test_reproduce.py runs --quick against them. Changing an entry is a reviewed edit: say why.
claims:
  stewart_lead_below_nc:
    full:
      outcome: PASS
      figure: 0.334641
      tolerance: ratio < 1
    quick: skipped
  stewart_strict_lag_below_nc:
    full:
      outcome: PASS
      figure: 0.141849
      tolerance: ratio < 1
    quick: skipped
  planar_endpoint_within_band:
    full:
      outcome: PASS
      figure: 0.0673867
      tolerance: < 10
    quick:
      outcome: PASS
      figure: 0.0673867
      tolerance: < 10
  planar_settling_table2:
    full:
      outcome: FAIL
      figure: 0
      tolerance: ours/paper within 1 +- 0.25
    quick:
      outcome: FAIL
      figure: 0.0
      tolerance: ours/paper within 1 +- 0.25
  planar_endpoint_table2:
    full:
      outcome: FAIL
      figure: 0.00949405
      tolerance: ours/paper within 1 +- 0.25
    quick:
      outcome: FAIL
      figure: 0.00949405
      tolerance: ours/paper within 1 +- 0.25
  arrow_regularisation_removes_antagonism:
    full:
      outcome: PASS
      figure: 0.000135349
      tolerance: ratio < 0.01
    quick:
      outcome: PASS
      figure: 0.000135423
      tolerance: ratio < 0.01
  arrow_table3_rmset_encoder:
    full:
      outcome: FAIL
      figure: 0.353865
      tolerance: ours/paper within 1 +- 0.5
    quick: skipped
  arrow_table3_rmset_truth:
    full:
      outcome: FAIL
      figure: 20.772
      tolerance: ours/paper within 1 +- 0.5
    quick: skipped
  h4_test1_xw_below_0p4mm:
    full:
      outcome: PASS
      figure: 0.0810726
      tolerance: < 0.4
    quick: skipped
  h4_test1_orientation_below_0p12deg:
    full:
      outcome: PASS
      figure: 0.0904258
      tolerance: < 0.12
    quick: skipped
  h4_test2_ratio_xw:
    full:
      outcome: PASS
      figure: 0.983612
      tolerance: ours/paper within 1 +- 0.2
    quick: skipped
  h4_test2_ratio_yw:
    full:
      outcome: FAIL
      figure: 2.21765
      tolerance: ours/paper within 1 +- 0.2
    quick: skipped
  h4_test2_ratio_zw:
    full:
      outcome: PASS
      figure: 0.894256
      tolerance: ours/paper within 1 +- 0.2
    quick: skipped
  h4_impedance_presses_less:
    full:
      outcome: FAIL
      figure: 1.89579
      tolerance: ratio < 1
    quick: skipped
  veloce_ranking_rmset:
    full:
      outcome: PASS
      figure: 0.776798
      tolerance: every ratio next/previous < 1
    quick:
      outcome: PASS
      figure: 0.949661
      tolerance: every ratio next/previous < 1
  veloce_ranking_rmser:
    full:
      outcome: PASS
      figure: 0.732869
      tolerance: every ratio next/previous < 1
    quick:
      outcome: PASS
      figure: 0.94726
      tolerance: every ratio next/previous < 1
  veloce_pd_rmset_table2:
    full:
      outcome: FAIL
      figure: 1.65605
      tolerance: ours/paper within 1 +- 0.1
    quick: skipped
  veloce_pd_rmser_table2:
    full:
      outcome: PASS
      figure: 0.988443
      tolerance: ours/paper within 1 +- 0.1
    quick: skipped
  veloce_npd_rmser_table2:
    full:
      outcome: PASS
      figure: 0.987466
      tolerance: ours/paper within 1 +- 0.1
    quick: skipped
  veloce_apd_improvement_table2:
    full:
      outcome: FAIL
      figure: 58.3463
      tolerance: 98.1 +- 5 points
    quick: skipped
  veloce_affpd_improvement_table2:
    full:
      outcome: FAIL
      figure: 96.0393
      tolerance: 48.3 +- 5 points
    quick: skipped
  veloce_payload_affpd_below_apd:
    full:
      outcome: PASS
      figure: 0.00153146
      tolerance: ratio < 1
    quick:
      outcome: PASS
      figure: 0.003124
      tolerance: ratio < 1
