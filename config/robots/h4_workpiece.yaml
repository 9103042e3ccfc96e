# The H-4 of h4.yaml (every parameter the same) with the spherical workpiece as a contact obstacle and the force
# sensor on the table: the robot of seed 003 Test 2 (section 3: "Force sensor is attached on the fifth rotating axis").
name: h4_workpiece
extends: h4
plant:
  sensors:
    force_torque:
      # core/plant/wrench_sensor.py: the exact wrench across the table joint, tared for the table's and the workpiece's
      # weight at the present alpha, read in the table frame, with noise and quantisation (proposed: a small 6-axis
      # strain-gauge sensor; the seed gives no sensor data).
      - name: wrist
        joint: table
        frame: table
        tare: weight
        noise_force:       {value: 0.2,   unit: N,     source: "proposed: 0.2 N rms per force axis (small strain-gauge F/T sensor)"}
        noise_moment:      {value: 0.005, unit: "N*m", source: "proposed: 5 mN m rms per moment axis"}
        resolution_force:  {value: 0.05,  unit: N,     source: "proposed: 16-bit reading of +-1600 N"}
        resolution_moment: {value: 0.001, unit: "N*m", source: "proposed: 16-bit reading of +-32 N m"}
        seed: 3
  environment:
    contacts:
      # core/plant/contact.py: the workpiece sphere of Test 1 (R = 150 mm, centre 27.554 mm below the table axis in the
      # table frame) against a 3 mm ball-end tool tip; Hunt-Crossley penalty contact. None of it is in the seed.
      - type: sphere
        body: table
        tool: tool
        centre:            {value: [0.0, 0.0, -0.027554], unit: m, source: "proposed: the Test 1 sphere (h4_sphere_circle_id.yaml), circle at Zw = 116 mm"}
        radius:            {value: 0.150, unit: m, source: "proposed: notes 4.3 (sphere 150 mm)"}
        tool_radius:       {value: 0.003, unit: m, source: "proposed: 6 mm ball-end tool"}
        stiffness:         {value: 1.0e5, unit: N/m, source: "proposed: 100 N/mm, a stiff plastic workpiece (notes 4.3 propose 2e4 N/m); 6.5x P_K in z, so the deviation is the impedance's"}
        damping:           {value: 20.0, unit: s/m, source: "proposed: Hunt-Crossley d, restitution about 0.6 at 30 mm/s"}
        friction:          {value: 0.1, unit: "1", source: "proposed: lubricated steel on plastic"}
        friction_velocity: {value: 0.001, unit: m/s, source: "proposed: regularisation of the Coulomb friction below 1 mm/s"}
        safety_limit:      {value: 400.0, unit: N, source: "proposed: stop the run above 400 N (about 3x the seed's 140 N)"}
