"""One executable per control scheme: ``<scheme>_controller``, a controller node of that
scheme whose node name is ``<scheme>_controller`` (``ros2 run pkm_ros npd_controller``).

The executables follow the scheme registry, so a new scheme gets one without a hand edit:
`scheme_modules` lists the modules of ``pkm_ros/core/controllers`` that define ``CONTROLLER``
(what `pkm_ros.core.controllers.load_scheme` accepts), setup.py declares one console script per
module (`console_scripts`), and each script's ``<scheme>_main`` resolves here through the
module's ``__getattr__``.

This module imports only the standard library at its top, because setup.py loads it by path
before pkm_ros (or numpy) is installed.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path

MODULE = "pkm_ros.nodes.scheme_executables"  # also when setup.py loads this file by path
SUFFIX = "_controller"
# modules of pkm_ros.core.controllers that load_scheme refuses whatever they define
NOT_SCHEMES = frozenset({"base", "estimation"})
CONTROLLERS_DIR = Path(__file__).resolve().parents[1] / "core" / "controllers"


def _defines_controller(source: str) -> bool:
    """The module's top level assigns ``CONTROLLER`` (plainly or annotated)."""
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else \
            [node.target] if isinstance(node, ast.AnnAssign) else []
        if any(isinstance(t, ast.Name) and t.id == "CONTROLLER" for t in targets):
            return True
    return False


def scheme_modules(directory: Path = CONTROLLERS_DIR) -> list[str]:
    """The scheme names of the registry, sorted: every ``<name>.py`` in ``directory`` whose
    name is an identifier (not ``base`` or ``estimation``) and that defines ``CONTROLLER``.
    Found by reading the sources, without importing them."""
    names = []
    for path in sorted(Path(directory).glob("*.py")):
        name = path.stem
        if not name.isidentifier() or name.startswith("_") or name in NOT_SCHEMES:
            continue
        if _defines_controller(path.read_text(encoding="utf-8")):
            names.append(name)
    return names


def executable_name(scheme: str) -> str:
    """The executable, and node name, of scheme ``scheme``: ``<scheme>_controller``."""
    return scheme + SUFFIX


def console_scripts(directory: Path = CONTROLLERS_DIR) -> list[str]:
    """The ``console_scripts`` entries of every scheme, for setup.py."""
    return [f"{executable_name(s)} = {MODULE}:{s}_main" for s in scheme_modules(directory)]


def scheme_main(scheme: str) -> Callable[[list[str] | None], int]:
    """The entry point of ``<scheme>_controller``: `controller_node.main` with that scheme."""

    def main(args: list[str] | None = None) -> int:
        from pkm_ros.nodes.controller_node import main as controller_main

        return controller_main(args, scheme)

    main.__name__ = main.__qualname__ = f"{scheme}_main"
    main.__doc__ = f"Entry point of ``ros2 run pkm_ros {executable_name(scheme)}``."
    return main


def __getattr__(name: str) -> Callable[[list[str] | None], int]:
    """``<scheme>_main`` for every scheme of the registry (what the console scripts import)."""
    if name.endswith("_main") and name[:-len("_main")] in scheme_modules():
        return scheme_main(name[:-len("_main")])
    raise AttributeError(f"module {MODULE!r} has no attribute {name!r}")
