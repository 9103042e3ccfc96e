#!/usr/bin/env python3
"""``pkm-node``: what every container of docker/compose.yaml runs, one node of a graph.

    pkm-node plant|trajectory|recorder|controller [--index N] [--print]

It computes the node's ROS parameters exactly as the processes layout does
(`pkm_ros.tools.graph.node_parameters`: the readers the plant and the trajectory wait for,
the plant's participants, the command publishers the recorder waits for), writes them to a
params file and replaces itself with the node's executable:

    plant | trajectory | recorder | <scheme>_controller
        --ros-args -r __node:=NAME --params-file /tmp/pkm-params/NAME.yaml

``controller --index N`` is the experiment's N-th controller (default 1), run by the
executable of its scheme under its node name; the container exits 0 at once when the
experiment has fewer, or when external controllers drive the run. ``--print`` shows the
parameters and the command instead of running them.

The run comes from the environment (docker/compose.yaml passes it through):
  EXPERIMENT                an experiment name (the image's config) or a YAML path in the container
  PKM_DURATION, PKM_RATE    simulated time [s], control rate [Hz]; 0 or empty: the experiment's
  PKM_EXTERNAL_CONTROLLERS  node names (comma-separated) of the user's controllers that drive the
                            run instead of ours
  PKM_BAG_NAME              the recorder's bag folder under /bags (default <experiment>-<UTC time>)
  PKM_UID, PKM_GID          whose files the bag is (handed over when the recorder exits).
                            Default: the owner of /bags unless that is root, else the owner
                            of /owner (compose mounts docker/ there, read-only), so the bag
                            belongs to whoever owns the checkout.

Exit codes are the node's: 0 done, 3 run ended in error, 2 config error (also this script's
own), 4 recorder's bag missing messages.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

ROLES = ("plant", "trajectory", "recorder", "controller")
BAGS = Path("/bags")
OWNER_HINT = Path("/owner")
PARAMS_DIR = Path("/tmp/pkm-params")


def fail(message: str) -> None:
    print(f"pkm-node: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def number(variable: str) -> float | None:
    text = os.environ.get(variable, "").strip()
    if not text:
        return None
    try:
        value = float(text)
    except ValueError:
        fail(f"{variable}={text!r} is not a number")
    return value or None


def bag_owner() -> tuple[int, int] | None:
    """(uid, gid) the bag should belong to, or None to keep this process's."""
    uid, gid = os.environ.get("PKM_UID", "").strip(), os.environ.get("PKM_GID", "").strip()
    if uid:
        try:
            return int(uid), int(gid or uid)
        except ValueError:
            fail(f"PKM_UID={uid!r} / PKM_GID={gid!r} are not numbers")
    for folder in (BAGS, OWNER_HINT):
        if folder.is_dir() and folder.stat().st_uid != 0:
            return folder.stat().st_uid, folder.stat().st_gid
    return None


def record_as(owner: tuple[int, int] | None, command: list[str], bag: Path) -> int:
    """Run the recorder, then give ``owner`` the bag (and /bags, when docker created it for
    the mount). The recorder itself stays root like the other nodes: Fast DDS makes its
    shared-memory segments 0644, so a node of another user cannot talk to them (measured: a
    recorder dropped to another uid matched the graph and then received nothing)."""
    import signal
    import subprocess

    if owner is None or os.geteuid() != 0 or owner == (0, 0):
        os.execvp(command[0], command)
    recorder = subprocess.Popen(command)
    for number in (signal.SIGINT, signal.SIGTERM):  # docker stop: the recorder closes its bag
        signal.signal(number, lambda received, _frame: recorder.send_signal(received))
    code = recorder.wait()
    uid, gid = owner
    if BAGS.stat().st_uid == 0:
        os.chown(BAGS, uid, gid)
    for folder, _, files in os.walk(bag):
        os.chown(folder, uid, gid)
        for name in files:
            os.chown(os.path.join(folder, name), uid, gid)
    return code


def ros_yaml(name: str, params: dict[str, Any]) -> str:
    """A ROS 2 params file for node ``name`` (``/**``: whatever its namespace)."""
    import yaml

    return f"# {name}\n" + yaml.safe_dump({"/**": {"ros__parameters": params}},
                                          default_flow_style=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="pkm-node", description=__doc__.split("\n\n")[0])
    parser.add_argument("role", choices=ROLES)
    parser.add_argument("--index", type=int, default=1,
                        help="controller: the experiment's N-th controller (default 1)")
    parser.add_argument("--print", action="store_true", dest="show",
                        help="print the parameters and the command; run nothing")
    args = parser.parse_args(argv)

    experiment_name = os.environ.get("EXPERIMENT", "").strip()
    if not experiment_name:
        fail("EXPERIMENT is not set (an experiment name, e.g. planar_p2p_computed_torque)")
    external = tuple(n.strip() for n in os.environ.get("PKM_EXTERNAL_CONTROLLERS", "").split(",")
                     if n.strip())

    from pkm_ros.core.errors import PkmError
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.nodes.scheme_executables import executable_name
    from pkm_ros.tools.graph import node_parameters

    try:
        experiment = load_experiment(experiment_name).with_overrides(
            rate_hz=number("PKM_RATE"), duration_s=number("PKM_DURATION"))
    except PkmError as error:
        fail(str(error))
    specs = experiment.controller_specs()
    bag_name = os.environ.get("PKM_BAG_NAME", "").strip() or \
        f"{experiment.name}-{time.strftime('%Y%m%d-%H%M%S', time.gmtime())}"
    if "/" in bag_name or bag_name in (".", ".."):
        fail(f"PKM_BAG_NAME={bag_name!r} must be a folder name (the bag goes to /bags/NAME)")
    params = node_parameters(experiment, BAGS / bag_name, external_controllers=external)

    if args.role == "controller":
        if external:
            print(f"pkm-node: external controllers ({', '.join(external)}) drive "
                  f"{experiment.name}: no controller of ours runs", file=sys.stderr)
            return 0
        if not 1 <= args.index <= len(specs):
            print(f"pkm-node: {experiment.name} has {len(specs)} controller(s), none number "
                  f"{args.index}: nothing to run", file=sys.stderr)
            return 0
        if args.index == 1 and len(specs) > 2:
            print(f"pkm-node: {experiment.name} has {len(specs)} controllers and "
                  "docker/compose.yaml runs two (controller, controller_2): the others need "
                  "a service each (pkm-node controller --index 3, ...)", file=sys.stderr)
        spec = specs[args.index - 1]
        name, executable = spec.name, executable_name(spec.scheme)
    else:
        name, executable = args.role, args.role
    params_file = PARAMS_DIR / f"{name}.yaml"
    command = [executable, "--ros-args", "-r", f"__node:={name}", "--params-file",
               str(params_file)]
    if args.show:
        print(ros_yaml(name, params[name]), end="")
        print(" ".join(command))
        return 0
    PARAMS_DIR.mkdir(parents=True, exist_ok=True)
    params_file.write_text(ros_yaml(name, params[name]))
    print(f"pkm-node: {experiment.name}: {' '.join(command)}", file=sys.stderr, flush=True)
    if args.role == "recorder":
        return record_as(bag_owner(), command, BAGS / bag_name)
    os.execvp(executable, command)
    return 0  # not reached


if __name__ == "__main__":
    raise SystemExit(main())
