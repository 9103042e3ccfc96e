# Your controller in a container of its own, driving our plant, trajectory and recorder
# containers instead of our controller: here the README's example (examples/pd_controller.py,
# node my_pd) for planar_p2p_pid.
#
#   EXPERIMENT=planar_p2p_pid docker-compose -f docker/compose.yaml \
#       -f docker/compose.example-controller.yaml up
#
# For your own: copy this file, put your image and command in `my_pd`, rename it, and name
# your node(s) in PKM_EXTERNAL_CONTROLLERS (what the plant, the trajectory and the recorder
# wait for). Your container needs the same ROS_DOMAIN_ID, `network_mode: host` and `ipc: host`.

x-external: &external
  PKM_EXTERNAL_CONTROLLERS: ${PKM_EXTERNAL_CONTROLLERS:-my_pd}

services:
  plant:
    environment: *external
  trajectory:
    environment: *external
  recorder:
    environment: *external

  # Ours do not run (their services start only with this profile named; and were they
  # started, they would see PKM_EXTERNAL_CONTROLLERS and exit 0 at once).
  controller:
    profiles: [pkm-controllers]
  controller_2:
    profiles: [pkm-controllers]

  my_pd:
    image: ${MY_CONTROLLER_IMAGE:-pkm:latest}  # any image with rclpy; ours has it
    network_mode: host
    ipc: host
    environment:
      ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-0}
      ROS_AUTOMATIC_DISCOVERY_RANGE: ${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
    volumes:
      - ../examples:/examples:ro
    command: [python, /examples/pd_controller.py, --ros-args, -r, "__node:=my_pd"]
