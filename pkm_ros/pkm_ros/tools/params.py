"""ROS parameter files of an experiment's nodes (``pkm params``): one
``<node>.yaml`` per node, ``<node>: ros__parameters: {...}``, what the graph runners pass as
``-p`` lists; start a node from its file with ``--ros-args --params-file FILE``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from pkm_ros.core.experiment import Experiment, shipped_name
from pkm_ros.tools.graph import node_parameters


def parameter_files(experiment: Experiment, bag: Path | None,
                    external_controllers: tuple[str, ...] = ()) -> dict[str, str]:
    """The text of each node's parameter file, by node name (the processes layout's
    parameters: each node in its own process, the recorder writing ``bag``)."""
    files = {}
    shipped = shipped_name(experiment)
    for node, params in node_parameters(experiment, bag,
                                        external_controllers=external_controllers).items():
        if shipped is not None:
            params["experiment"] = shipped
        # an empty list has no type a parameter file can state; every such default is empty
        values: dict[str, Any] = {k: list(v) if isinstance(v, tuple) else v
                                  for k, v in params.items() if v != []}
        files[node] = yaml.safe_dump({node: {"ros__parameters": values}}, sort_keys=False)
    return files


def write_parameter_files(files: dict[str, str], out: Path) -> dict[str, Path]:
    """Write ``files`` into the new directory ``out``; return each node's path."""
    out.mkdir(parents=True)
    paths = {}
    for node, text in files.items():
        paths[node] = out / f"{node}.yaml"
        paths[node].write_text(text)
    return paths
