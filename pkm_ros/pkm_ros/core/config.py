"""YAML loading with one-line errors, the lookup of named configs in `config/`, and the
value and output-path rules every entry point (CLI flags, node parameters, YAML) shares.

Robot YAML stores every physical value as ``{value, unit, source}``; `physical` reads one and
checks its unit, so a parameter without unit or source cannot enter a model. Every mapping read
from YAML goes through `check_keys`, so a misspelt key is an error, not a silent default.
"""

from __future__ import annotations

import contextlib
import difflib
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pkm_ros.core.errors import ConfigError

CONFIG_KINDS = ("robots", "controllers", "experiments")
# what each kind of config file is called in messages ("experiment planar_p2p_pid.yaml: ...")
FILE_KINDS = {"robots": "robot", "controllers": "controller", "experiments": "experiment"}


class InvalidValueError(ConfigError):
    """A value that breaks its rule. The message says what is wrong (``must be > 0, got -5``)
    and, unless ``name`` is given, not whose value it is: each entry point names it its own
    way, a CLI flag (`named`: ``--rate: must be > 0, got -5``), a node's ROS parameter
    (`parameter`: ``plant: parameter 'rate_hz' must be > 0, got -5``) or a YAML key.

    Attributes:
        problem: What is wrong with the value.
        name: Whose value it is (an experiment field), if the raiser knows it.
    """

    def __init__(self, problem: str, name: str | None = None) -> None:
        super().__init__(f"{name}: {problem}" if name else problem)
        self.problem = problem
        self.name = name

    def named(self, name: str) -> ConfigError:
        """The error naming the value ``name`` (a CLI flag or a dotted YAML path)."""
        return ConfigError(f"{name}: {self.problem}")

    def parameter(self, node: str, parameter: str | None = None) -> ConfigError:
        """The error naming ROS parameter ``parameter`` (default: `name`) of node ``node``."""
        return ConfigError(f"{node}: parameter '{parameter or self.name}' {self.problem}")


def named(name: str, check: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """``check(*args, **kwargs)`` with an `InvalidValueError` it raises named ``name`` (a flag)."""
    try:
        return check(*args, **kwargs)
    except InvalidValueError as error:
        raise error.named(name) from None


def number_or_text(text: str) -> int | float | str:
    """A text as YAML would read a scalar: an int, else a float, else the text itself (a
    ``--fault`` option's value, a /diagnostics status value)."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def checked_number(value: Any, *, integer: bool = False, minimum: float | None = None,
                   above: float | None = None, maximum: float | None = None,
                   unit: str = "", why: str = "", strings: bool = False) -> Any:
    """``value`` as a finite float (or an int with ``integer``) within its bounds.

    Args:
        value: What the user gave (a YAML scalar, a ROS parameter, a parsed flag).
        integer: Require an integer (a bool is not one).
        minimum: Smallest accepted value.
        above: Accepted values are > this.
        maximum: Largest accepted value.
        unit: Unit named with ``maximum`` in the message.
        why: Reason given with ``maximum`` in the message.
        strings: Accept a numeric string (PyYAML reads ``1.0e8`` as one).

    Raises:
        InvalidValueError: Not a number, not finite, or out of bounds.
    """
    if strings and isinstance(value, str):
        with contextlib.suppress(ValueError):
            value = float(value)
    if integer:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InvalidValueError(f"expected an integer, got {value!r}")
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InvalidValueError(f"expected a number, got {value!r}")
    else:
        value = float(value)
        if not math.isfinite(value):
            raise InvalidValueError(f"must be finite, got {value}")
    if above is not None and not value > above:
        raise InvalidValueError(f"must be > {above:g}, got {value}")
    if minimum is not None and not value >= minimum:
        raise InvalidValueError(f"must be >= {minimum:g}, got {value}")
    if maximum is not None and not value <= maximum:
        reason = f" ({why})" if why else ""
        raise InvalidValueError(f"must be <= {maximum:g}{' ' + unit if unit else ''}{reason}, got "
                           f"{value:g}")
    return value


def one_of(value: Any, choices: Iterable[str]) -> str:
    """``value`` if it is one of ``choices``.

    Raises:
        InvalidValueError: It is not (the message lists the choices).
    """
    known = tuple(choices)
    if not isinstance(value, str) or value not in known:
        raise InvalidValueError(f"expected one of {', '.join(known)}, got {value!r}")
    return value


def node_name(value: Any) -> str:
    """The rule "a ROS node name" (letters, digits and underscores, not starting with a
    digit)."""
    if not isinstance(value, str) or not value or value[0].isdigit() or \
            not value.replace("_", "a").isalnum() or not value.isascii():
        raise InvalidValueError(f"expected a ROS node name (letters, digits, _), got {value!r}")
    return value


class UnknownKeyError(ConfigError):
    """A mapping holds a key its reader does not know (most often a misspelt one).

    Attributes:
        where: Dotted path of the mapping, as the reader names it (``planar_p2p_pid.trajectory``).
        key: The unknown key.
        suggestion: The closest known key, if one is close.
    """

    def __init__(self, where: str, key: str, suggestion: str | None) -> None:
        self.where, self.key, self.suggestion = where, key, suggestion
        super().__init__(self._text(f"{where}: ", key))

    def _text(self, prefix: str, path: str) -> str:
        hint = f" (did you mean '{self.suggestion}'?)" if self.suggestion else ""
        return f"{prefix}unknown key '{path}'{hint}"

    def in_file(self, label: str, root: str) -> ConfigError:
        """The error naming the file it is in: ``label`` (``experiment x.yaml``), then the key's
        path below ``root`` (the ``where`` of the file's top level), e.g. ``experiment
        x.yaml: unknown key 'trajectory.duraton_s' (did you mean 'duration_s'?)``. An error
        in a mapping that is not below ``root`` is returned as it is."""
        if self.where == root:
            return ConfigError(self._text(f"{label}: ", self.key))
        if self.where.startswith((f"{root}.", f"{root}[")):
            below = self.where[len(root):].lstrip(".")
            return ConfigError(self._text(f"{label}: ", f"{below}.{self.key}"))
        return self


def check_keys(data: Mapping[Any, Any], known: Iterable[str], where: str) -> None:
    """Refuse a key of ``data`` that is not in ``known``: what every reader of a YAML mapping
    (experiment, robot, gains, plant part, trajectory, ...) calls before reading it.

    Args:
        data: The mapping as read.
        known: Every key its reader understands (required and optional).
        where: Dotted path of ``data`` for the message.

    Raises:
        UnknownKeyError: The first unknown key in file order, with the closest known key
            (difflib) as a suggestion.
    """
    allowed = tuple(known)
    for key in data:
        if key not in allowed:
            raise UnknownKeyError(where, str(key), closest_key(str(key), allowed))


def closest_key(key: str, known: tuple[str, ...]) -> str | None:
    """The known key ``key`` most likely misspells: the closest by difflib's ratio (>= 0.6),
    else the longest known key that starts ``key`` or that ``key`` starts (``kp_typo``:
    ``kp``), else the closest with a ratio >= 0.5 (``ko``: ``kp``), else None."""
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    if close:
        return close[0]
    prefixes = [k for k in known if len(k) >= 2 and (key.startswith(k) or k.startswith(key))]
    if prefixes:
        return max(prefixes, key=len)
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.5)
    return close[0] if close else None


@contextlib.contextmanager
def naming_file(kind: str, path: Path, root: str) -> Iterator[None]:
    """Within, an unknown key in a mapping read from ``path`` (config folder ``kind``, its
    top level named ``root`` in messages) is reported naming the file and the key path."""
    try:
        yield
    except UnknownKeyError as error:
        raise error.in_file(f"{FILE_KINDS.get(kind, kind)} {path.name}", root) from None


# bag options, the same for ``pkm run --storage/--compression`` and the recorder's parameters
# (BAG_STORAGES is pkm_ros.bags.metadata.STORAGES, which the core does not import)
BAG_STORAGES = ("mcap", "sqlite3")
BAG_COMPRESSIONS = ("none", "zstd")


# -- output paths: checked before anything runs, nothing created while checking ----------------
def _nearest_existing(path: Path) -> Path:
    parent = path.absolute().parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    return parent


def _check_writable_parent(path: Path) -> None:
    """Refuse ``path`` unless its folder exists and takes a new file, or can be created.

    A probe file (unlinked at once) tells the truth where permission bits do not: a read-only
    file system, /sys or /proc, a root user."""
    parent = _nearest_existing(path)
    if not parent.is_dir():
        raise InvalidValueError(f"cannot be written: {parent} is not a directory")
    try:
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as error:
        reason = error.strerror or type(error).__name__
        raise InvalidValueError(f"cannot be written: {parent} does not take new files ({reason})"
                           ) from None


def plot_suffixes() -> tuple[str, ...]:
    """File suffixes matplotlib writes (``.png``, ``.pdf``, ``.svg``, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(f".{kind}" for kind in FigureCanvasBase.get_supported_filetypes()))


def check_output_file(value: str | os.PathLike[str], suffixes: Iterable[str]) -> Path:
    """An output file (``--metrics-json``, ``--json``, ``--plot``), checked before the run: a
    suffix of ``suffixes``, not a directory, and in a folder that takes new files or can be
    created. Nothing is created on disk.

    Raises:
        InvalidValueError: The path breaks one of these rules (the caller names the flag).
    """
    path = Path(value)
    allowed = tuple(suffixes)
    if path.suffix.lower() not in allowed:
        raise InvalidValueError(f"expected a {' or '.join(allowed)} file, got {value}"
                           if len(allowed) <= 2 else
                           f"expected a file type matplotlib writes ({', '.join(allowed)}), "
                           f"got {value}")
    if path.is_dir():
        raise InvalidValueError(f"{value} is a directory")
    if path.exists() and not os.access(path, os.W_OK):
        raise InvalidValueError(f"cannot be written: {value} is read-only")
    _check_writable_parent(path)
    return path


def check_plot_file(value: str | os.PathLike[str]) -> Path:
    """`check_output_file` for a figure: any format matplotlib writes."""
    return check_output_file(value, plot_suffixes())


def check_new_directory(value: str | os.PathLike[str]) -> Path:
    """A directory to be created by the run (``--bag``, a recorder's ``bag_path``): it must
    not exist and its folder must take new entries or be creatable. Nothing is created.

    Raises:
        InvalidValueError: The path exists or cannot be created (the caller names it).
    """
    if not str(value):
        raise InvalidValueError("is required (a directory to create)")
    path = Path(value)
    if path.exists() or path.is_symlink():
        raise InvalidValueError(f"{path} already exists (choose a new directory)")
    _check_writable_parent(path)
    return path


def make_parents(paths: Iterable[Path | None]) -> list[Path]:
    """Create the missing folders of ``paths``; return those created, deepest first (what to
    remove if the command then fails before writing)."""
    created: list[Path] = []
    for path in paths:
        if path is None:
            continue
        missing = []
        parent = path.absolute().parent
        while not parent.exists():
            missing.append(parent)
            parent = parent.parent
        for folder in reversed(missing):
            folder.mkdir()
            created.append(folder)
    return created[::-1]


def remove_empty(folders: Iterable[Path]) -> None:
    """Remove each of ``folders`` that is still empty (deepest first)."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


def config_dir() -> Path:
    """Return the directory holding robots/, controllers/ and experiments/.

    Order: ``$PKM_CONFIG_DIR``; the source checkout (``<repo>/config``); the copy a wheel
    carries as package data (``pkm_ros/config``); the installed share directory of an
    ament/colcon install (``<prefix>/share/pkm_ros/config``).
    """
    env = os.environ.get("PKM_CONFIG_DIR")
    if env:
        return Path(env)
    checkout = Path(__file__).resolve().parents[3] / "config"
    if (checkout / "robots").is_dir():
        return checkout
    packaged = Path(__file__).resolve().parents[1] / "config"
    if (packaged / "robots").is_dir():
        return packaged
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
    # PyYAML (YAML 1.1) reads exponents without a sign, e.g. 1.0e8, as strings.
    return float(named(f"{where}.{key}", checked_number, data[key], strings=True,
                       above=0.0 if positive else None))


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
