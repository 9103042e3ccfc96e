# One container per node of any experiment's graph (Compose specification: docker-compose
# v1.28+ and Compose v2). Build the image first (docker/build.sh), then:
#
#   EXPERIMENT=veloce_p2p_affpd docker-compose -f docker/compose.yaml up
#
# Every container runs `pkm-node ROLE` (docker/pkm_node.py): it gives its node the processes
# layout's parameters (pkm_ros.tools.graph.node_parameters) in a params file and runs the
# node's executable (plant, trajectory, recorder, <scheme>_controller). Nodes exit 0 when the
# run is done, 3 when it ended in error, 2 on a config error; the recorder 4 when its bag
# misses messages. The bag lands in runs/containers/<experiment>-<UTC time>/ of the checkout
# (PKM_BAGS: another folder), owned by the checkout's owner (PKM_UID/PKM_GID: someone else).
#
# Fast DDS between containers: `network_mode: host` with `ipc: host` (shared memory). Without
# ipc: host the nodes discover each other but no data flows.

x-node: &node
  image: ${PKM_IMAGE:-pkm:latest}
  network_mode: host
  ipc: host
  environment: &environment
    EXPERIMENT: ${EXPERIMENT:?set EXPERIMENT to an experiment name (config/experiments)}
    PKM_DURATION: ${PKM_DURATION:-0}
    PKM_RATE: ${PKM_RATE:-0}
    PKM_EXTERNAL_CONTROLLERS: ${PKM_EXTERNAL_CONTROLLERS:-}
    PKM_BAG_NAME: ${PKM_BAG_NAME:-}
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-0}
    ROS_AUTOMATIC_DISCOVERY_RANGE: ${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}

services:
  plant:
    <<: *node
    command: [pkm-node, plant]

  trajectory:
    <<: *node
    command: [pkm-node, trajectory]

  # The experiment's controller, run by its scheme's executable under its node name.
  controller:
    <<: *node
    command: [pkm-node, controller]

  # The second controller of an experiment with two (e.g. arrow_pyramid_pidff_pass); with
  # one, this container says so and exits 0 at once. (Three or more: add controller_3, ...)
  controller_2:
    <<: *node
    command: [pkm-node, controller, --index, "2"]

  recorder:
    <<: *node
    command: [pkm-node, recorder]
    environment:
      <<: *environment
      PKM_UID: ${PKM_UID:-}
      PKM_GID: ${PKM_GID:-}
    volumes:
      - ${PKM_BAGS:-../runs/containers}:/bags
      - .:/owner:ro  # only to learn who owns the checkout, whose the bag then is
