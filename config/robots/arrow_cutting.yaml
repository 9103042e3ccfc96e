# ARROW with a milling force on the tool: arrow.yaml plus plant.environment. The controllers do not
# know the force.
name: arrow_cutting
extends: arrow
plant:
  environment:
    wrenches:
      # Finishing cut with a 2-flute 10 mm end mill at 12000 rpm (assumed; seed 002 gives no cutting data):
      # a constant force plus the tooth-passing ripple at 2 x 200 Hz = 400 Hz, in world axes on the tool,
      # and its reaction on the part (the table) so that the pair is internal to the machine.
      - frame: tool
        axes: world
        type: periodic
        offset:    {value: [-20.0, 30.0, 10.0, 0.0, 0.0, 0.0], unit: "N, N*m", source: "assumed: finishing cut in aluminium, feed force 20 N along -x, 30 N pushing the tool back along +y, 10 N axial"}
        amplitude: {value: [15.0, 20.0, 5.0, 0.0, 0.0, 0.0], unit: "N, N*m", source: "assumed: tooth-passing ripple of about 70 % of the mean force"}
        frequency: {value: 400.0, unit: Hz, source: "assumed: 2 teeth x 12000 rpm / 60"}
        phase:     {value: 0.0, unit: rad, source: "assumed"}
      - frame: table
        axes: world
        type: periodic
        offset:    {value: [20.0, -30.0, -10.0, 0.0, 0.0, 0.0], unit: "N, N*m", source: "the reaction of the tool's force on the part (same source)"}
        amplitude: {value: [-15.0, -20.0, -5.0, 0.0, 0.0, 0.0], unit: "N, N*m", source: "the reaction of the tool's ripple"}
        frequency: {value: 400.0, unit: Hz, source: "assumed: 2 teeth x 12000 rpm / 60"}
        phase:     {value: 0.0, unit: rad, source: "assumed"}
