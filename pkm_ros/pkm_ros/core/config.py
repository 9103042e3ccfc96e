"""YAML loading with one-line errors, and the lookup of named configs in `config/`.

Robot YAML stores every physical value as ``{value, unit, source}``; `physical` reads one and
checks its unit, so a parameter without unit or source cannot enter a model.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pkm_ros.core.errors import ConfigError

CONFIG_KINDS = ("robots", "controllers", "experiments")


def config_dir() -> Path:
    """Return the directory holding robots/, controllers/ and experiments/.

    Order: ``$PKM_CONFIG_DIR``; the source checkout (``<repo>/config``); the installed share
    directory of an ament/colcon install (``<prefix>/share/pkm_ros/config``).
    """
    env = os.environ.get("PKM_CONFIG_DIR")
    if env:
        return Path(env)
    checkout = Path(__file__).resolve().parents[3] / "config"
    if (checkout / "robots").is_dir():
        return checkout
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        shared = Path(prefix) / "share" / "pkm_ros" / "config"
        if prefix and (shared / "robots").is_dir():
            return shared
    raise ConfigError(
        "cannot find the pkm config directory: set PKM_CONFIG_DIR or run from a checkout"
    )


def resolve(kind: str, name_or_path: str | os.PathLike[str]) -> Path:
    """Find a config file by name in ``config/<kind>/`` or by path.

    Args:
        kind: One of ``robots``, ``controllers``, ``experiments``.
        name_or_path: A bare name (``planar2dof``) or a path to a YAML file.

    Raises:
        ConfigError: The file does not exist; the message lists the known names.
    """
    text = str(name_or_path)
    path = Path(text)
    if path.suffix in (".yaml", ".yml") or os.sep in text:
        if not path.is_file():
            raise ConfigError(f"{kind[:-1]} file not found: {text}")
        return path
    directory = config_dir() / kind
    candidate = directory / f"{text}.yaml"
    if candidate.is_file():
        return candidate
    known = ", ".join(sorted(p.stem for p in directory.glob("*.yaml"))) or "none"
    raise ConfigError(f"unknown {kind[:-1]} '{text}' (known: {known})")


def load_yaml(path: Path) -> dict[str, Any]:
    """Read a YAML mapping, turning parser errors into a one-line ConfigError."""
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        problem = getattr(error, "problem", error)
        raise ConfigError(f"malformed YAML in {path}{where}: {problem}") from None
    except OSError as error:
        raise ConfigError(f"cannot read {path}: {error.strerror}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    return data


def section(data: Mapping[str, Any], key: str, where: str) -> dict[str, Any]:
    """Return the mapping ``data[key]`` or raise naming ``where.key``."""
    value = data.get(key)
    if not isinstance(value, dict):
        raise ConfigError(f"{where}.{key}: missing or not a mapping")
    return value


def number(data: Mapping[str, Any], key: str, where: str, *, positive: bool = False,
           default: float | None = None) -> float:
    """Return ``data[key]`` as a finite float.

    Args:
        data: The mapping to read.
        key: Field name.
        where: Dotted path of ``data`` for the error message.
        positive: Require a value > 0.
        default: Value used when the key is absent; None makes the key required.
    """
    if key not in data:
        if default is None:
            raise ConfigError(f"{where}.{key}: missing")
        return default
    value = data[key]
    if isinstance(value, str):
        # PyYAML (YAML 1.1) reads exponents without a sign, e.g. 1.0e8, as strings.
        with contextlib.suppress(ValueError):
            value = float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}.{key}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"{where}.{key}: must be finite, got {value}")
    if positive and value <= 0.0:
        raise ConfigError(f"{where}.{key}: must be > 0, got {value}")
    return value


def physical(params: Mapping[str, Any], key: str, unit: str, where: str = "parameters",
             *, positive: bool = False) -> float:
    """Read a ``{value, unit, source}`` entry and check that its unit is ``unit``.

    Raises:
        ConfigError: The entry is missing, has another unit, or has no source.
    """
    return number(_physical_entry(params, key, unit, where), "value", f"{where}.{key}",
                  positive=positive)


def _physical_entry(params: Mapping[str, Any], key: str, unit: str,
                    where: str) -> Mapping[str, Any]:
    """The ``{value, unit, source}`` mapping ``params[key]``, its unit and source checked."""
    entry = params.get(key)
    if not isinstance(entry, dict):
        raise ConfigError(f"{where}.{key}: missing (expected {{value, unit, source}})")
    if entry.get("unit") != unit:
        raise ConfigError(f"{where}.{key}.unit: expected '{unit}', got {entry.get('unit')!r}")
    if not str(entry.get("source", "")).strip():
        raise ConfigError(f"{where}.{key}.source: every physical parameter needs a source")
    return entry


def per_joint(data: dict[str, Any], key: str, where: str, n: int, *,
              minimum: float | None = 0.0, default: float | None = None) -> np.ndarray:
    """A per-joint (or per-DOF) setting given as one number (all) or a list of ``n`` numbers,
    finite and (unless ``minimum`` is None) >= ``minimum``."""
    if key not in data:
        if default is None:
            raise ConfigError(f"{where}.{key}: missing")
        return np.full(n, float(default))
    raw = data[key]
    values = np.atleast_1d(np.asarray(raw, dtype=object))
    try:
        array = np.array([float(v) for v in values], dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(
            f"{where}.{key}: expected a number or a list of numbers, got {raw!r}") from None
    if isinstance(raw, bool) or any(isinstance(v, bool) for v in values):
        raise ConfigError(f"{where}.{key}: expected numbers, got {raw!r}")
    if array.size == 1:
        array = np.full(n, array[0])
    if array.size != n:
        raise ConfigError(f"{where}.{key}: expected 1 or {n} values, got {array.size}")
    if not np.all(np.isfinite(array)):
        raise ConfigError(f"{where}.{key}: values must be finite, got {raw!r}")
    if minimum is not None and np.any(array < minimum):
        raise ConfigError(f"{where}.{key}: values must be >= {minimum:g}, got {raw!r}")
    return array


def physical_per_joint(params: Mapping[str, Any], key: str, unit: str, where: str, n: int, *,
                       minimum: float | None = 0.0, default: float | None = None) -> np.ndarray:
    """Read a ``{value, unit, source}`` entry whose value is one number (all joints) or a list
    of ``n``, check its unit and source, and return the ``n`` values.

    Args:
        params: The mapping holding the entry.
        key: Entry name.
        unit: Required unit string (SI).
        where: Dotted path of ``params`` for the error message.
        n: Number of joints.
        minimum: Smallest accepted value (None: no bound).
        default: Value for every joint when the entry is absent; None makes it required.
    """
    if key not in params and default is not None:
        return np.full(n, float(default))
    entry = dict(_physical_entry(params, key, unit, where))
    return per_joint(entry, "value", f"{where}.{key}", n, minimum=minimum)


def merged(base: dict[str, Any], changes: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``changes`` applied: mappings merged key by key, other values replaced
    (how a YAML that ``extends`` another overrides it)."""
    out = dict(base)
    for key, value in changes.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = value
    return out


Inherit = Callable[[dict[str, Any], dict[str, Any]], tuple[dict[str, Any], dict[str, Any]]]


def load_extending(path: Path, kind: str, inherit: Inherit | None = None,
                   chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """A config file's mapping on top of the one of the same ``kind`` it ``extends`` (if any),
    merged key by key (`merged`).

    Args:
        path: The file.
        kind: Its config folder (``robots``, ``experiments``) where ``extends`` is looked up.
        inherit: (parent, child) -> (parent, child) adjusted before merging (what a child
            does not inherit).
        chain: Files already on the way (cycle detection).

    Raises:
        ConfigError: A malformed ``extends`` or a file that extends itself.
    """
    data = load_yaml(path)
    base = data.pop("extends", None)
    if base is None:
        return data
    if not isinstance(base, str) or not base:
        article = "an" if kind[0] in "aeiou" else "a"
        raise ConfigError(f"{path.stem}.extends: expected {article} {kind[:-1]} name, got "
                          f"{base!r}")
    base_path = resolve(kind, base)
    if base_path.resolve() in (path.resolve(), *chain):
        raise ConfigError(f"{path.stem}.extends: {base} extends itself (directly or not)")
    parent = load_extending(base_path, kind, inherit, (path.resolve(), *chain))
    if inherit is not None:
        parent, data = inherit(parent, data)
    return merged(parent, data)
