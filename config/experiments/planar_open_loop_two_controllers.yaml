# planar_open_loop_force with each slider driven by its own controller node (issue 10): two
# open_loop controllers, left owning d1 and right owning d3, each publishing commands that name
# only its actuator; the plant assembles one command per stamp from both. Same forces, so the
# run must equal planar_open_loop_force bit for bit (tests/integration/test_graph_layouts.py).
name: planar_open_loop_two_controllers
extends: planar_open_loop_force
controllers:
  - name: left_controller
    scheme: open_loop
    actuators: [d1]
    gains: {signal: constant, offset: 1.0}     # [N]
  - name: right_controller
    scheme: open_loop
    actuators: [d3]
    gains: {signal: constant, offset: -0.5}    # [N]
