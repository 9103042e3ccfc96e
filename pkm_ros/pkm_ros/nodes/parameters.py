"""ROS parameters of the pkm nodes, declared and checked the way ``pkm`` checks its flags.

Each parameter is declared with dynamic typing, so that a wrong-typed override
(``rate_hz:=fast``) reaches the check here instead of failing inside rclpy. The value is then
given the default's type (an int is a float where a float is expected; nothing else converts)
and, where a parameter matches a CLI flag, checked by the function the CLI applies to that flag
(`pkm_ros.core.experiment.check_rate_hz` for ``rate_hz`` and ``--rate``,
`pkm_ros.core.config.check_new_directory` for ``bag_path`` and ``--bag``, ...). A refusal is a
`ConfigError` whose one line names the node and the parameter::

    plant: parameter 'command_delay_steps' must be >= 0, got -3

which `pkm_ros.nodes.common.spin_node` prints on stderr with exit code 2.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node

from pkm_ros.core.config import InvalidValueError, checked_number, node_name
from pkm_ros.core.errors import ConfigError

T = TypeVar("T")
Check = Callable[[Any], Any]

# Smallest MCAP chunk the bag writer accepts (pkm_ros/bags/mcap_writer.py) [bytes].
MIN_CHUNK_SIZE_BYTES = 1024


def declare(node: Node, name: str, default: T, check: Check | None = None,
            description: str = "") -> T:
    """Declare ROS parameter ``name`` of ``node`` (unless it is already) and return its
    value, checked.

    Args:
        node: The node.
        name: Parameter name.
        default: Its value when not overridden; its type is the parameter's (bool, int, float,
            str, or a list for gains).
        check: The value's rule (returns the value, raises InvalidValueError), shared with the
            CLI flag of the same meaning if there is one.
        description: Shown by ``ros2 param describe``.

    Raises:
        ConfigError: A value of another type or outside its rule, naming node and parameter.
    """
    descriptor = ParameterDescriptor(description=description, dynamic_typing=True)
    try:
        # a managed node configured again reads its parameters as they are then
        value = node.get_parameter(name).value if node.has_parameter(name) else \
            node.declare_parameter(name, default, descriptor).value
    except ParameterException as error:
        raise ConfigError(f"{node.get_name()}: parameter '{name}' {error}") from None
    try:
        value = typed(value, default)
        return check(value) if check is not None else value
    except InvalidValueError as error:
        raise error.parameter(node.get_name(), name) from None


def typed(value: Any, default: Any) -> Any:
    """``value`` as the type of ``default`` (an int where a float is expected).

    Raises:
        InvalidValueError: ``value`` has another type.
    """
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise InvalidValueError(f"expected true or false, got {value!r}")
        return value
    if isinstance(default, int):
        return checked_number(value, integer=True)
    if isinstance(default, float):
        return float(checked_number(value))
    if isinstance(default, str) and not isinstance(value, str):
        raise InvalidValueError(f"expected a string, got {value!r}")
    return value


def at_least(minimum: float) -> Check:
    """The rule "a number >= ``minimum``"."""
    return lambda value: checked_number(value, integer=isinstance(value, int),
                                        minimum=minimum)


def positive(value: Any) -> float:
    """The rule "a finite number > 0"."""
    return float(checked_number(value, above=0.0))


def zero_or(check: Check) -> Check:
    """``check``, except that 0 passes ("keep the experiment's value")."""
    return lambda value: value if value == 0 else check(value)


def node_names(value: Any) -> list[str]:
    """The rule "a list of ROS node names"."""
    if not isinstance(value, list):
        raise InvalidValueError(f"expected a list of node names, got {value!r}")
    return [node_name(name) for name in value]


def required(what: str) -> Check:
    """The rule "a non-empty string", ``what`` saying what it names."""
    def check(value: str) -> str:
        if not value:
            raise InvalidValueError(f"is required ({what})")
        return value

    return check


def chunk_size(value: int) -> int:
    """The rule of ``chunk_size_bytes``: an integer >= MIN_CHUNK_SIZE_BYTES."""
    return int(checked_number(value, integer=True, minimum=MIN_CHUNK_SIZE_BYTES))
