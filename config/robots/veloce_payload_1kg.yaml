# VELOCE of seed 004 carrying a 1 kg payload on the tool: identical to veloce.yaml except name and payload.
# The plant carries the payload; the paper model's nominal Phi (what APD uses, AFFPD's start) keeps m_load = 0.
name: veloce_payload_1kg
extends: veloce
payload:
  mass:       {value: 1.0, unit: kg, source: "assumed: 1 kg pick-and-place part (seed 004 section 4: VELOCE holds up to 10 kg)"}
  inertia_zz: {value: 0.0, unit: "kg*m^2", source: "assumed: compact part on the tool axis (point mass); Phi has no column for a payload inertia"}
