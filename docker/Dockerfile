# One image for every node of the pkm graph (plant, trajectory, <scheme>_controller, recorder)
# and the pkm CLI. Built from a host wheelhouse, with no network in the build:
#
#   docker/build.sh                      # wheelhouse + `docker build --network none`
#
# The build context is the one docker/build.sh stages: this file, wheels/ (the third-party
# wheels of docker/requirements.txt at the versions of ../requirements.txt) and pkm/ (the
# pkm_ros and pkm_interfaces_py wheels built from the checkout, and pkm_node.py).

# Any Debian-like image with CPython 3.11 (the ROS wheels are cp311): a public
# python:3.11-slim-bookworm, or the debootstrap base of docker/debootstrap-base.sh.
ARG BASE=python:3.11-slim-bookworm
FROM ${BASE} AS runtime

# pin (Pinocchio) needs libgomp.so.1 at import time. The debootstrap base has it; a slim image
# gets it from apt, which then needs the network (build without --network none).
RUN if ! ldconfig -p | grep -q 'libgomp\.so\.1'; then \
        apt-get update && apt-get install -y --no-install-recommends libgomp1 \
        && rm -rf /var/lib/apt/lists/*; \
    fi \
    && python3 -c 'import sys; assert sys.version_info[:2] == (3, 11), \
        f"the pkm wheels are CPython 3.11, this base has {sys.version.split()[0]}"' \
    && python3 -m venv /opt/pkm

# -- the third-party packages, installed in a stage of their own: the final image has neither
# the wheels nor the C/C++ headers some wheels carry (~200 MB of Pinocchio's and Boost's), and
# every container of it costs less to create and remove on vfs storage, which copies it whole.
FROM runtime AS packages
COPY wheels /tmp/wheels
RUN /opt/pkm/bin/pip install --no-index --no-cache-dir --disable-pip-version-check \
        --find-links /tmp/wheels -r /tmp/wheels/requirements.txt -c /tmp/wheels/constraints.txt \
    && rm -rf /tmp/wheels /opt/pkm/lib/python3.11/site-packages/cmeel.prefix/include \
    && find /opt/pkm -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.hxx' -o -name '*.ipp' \
        -o -name '*.a' \) -delete \
    && find /opt/pkm -type d -empty -delete

FROM runtime
COPY --from=packages /opt/pkm /opt/pkm

# AMENT_PREFIX_PATH: what `. install/setup.sh` gives a ROS install. The ament index then
# resolves pkm_ros (ros2 run), and pkm_ros finds its config in /opt/pkm/share/pkm_ros/config.
ENV PATH=/opt/pkm/bin:$PATH \
    AMENT_PREFIX_PATH=/opt/pkm \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1
WORKDIR /tmp
CMD ["pkm", "--help"]

# pkm itself (and pkm-node, the entry point of every container of docker/compose.yaml): one
# COPY and one RUN, the only steps a change of pkm's code rebuilds (on vfs every step copies
# the whole file system).
COPY pkm /tmp/pkm
RUN pip install --no-index --no-deps /tmp/pkm/*.whl \
    && sed '1s|.*|#!/opt/pkm/bin/python|' /tmp/pkm/pkm_node.py >/usr/local/bin/pkm-node \
    && chmod 755 /usr/local/bin/pkm-node \
    && rm -rf /tmp/pkm \
    && python -c 'import pinocchio, rclpy; from pkm_ros.core.config import config_dir; \
        from pkm_ros.core.experiment import load_experiment; \
        load_experiment("planar_p2p_computed_torque"); print("pkm config:", config_dir())'
