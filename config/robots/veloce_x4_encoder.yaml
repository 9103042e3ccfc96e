# VELOCE of seed 004 with plain x4 quadrature decoding of its 5000 ppr encoders (20000 counts/rev): identical to
# veloce.yaml except name and encoder_counts_per_rev. A sensitivity variant: the seed 004 Table 2 gains meet a
# 3.14e-4 rad quantization step here (experiments veloce_p2p_{npd,apd,affpd}_x4_encoder).
# Every physical value: {value, unit (SI), source}. The seed gives the actuators, the encoders and the
name: veloce_x4_encoder
extends: veloce
plant:
  sensors:
    encoder:
      resolution: {value: 0.0003141592653589793, unit: rad, source: "2 pi / 20000 counts per rev: seed 004 section 4 (5000 pulses/rev); assumed x4 quadrature decoding (3.14e-4 rad/count)"}
