"""Managed (lifecycle) nodes: every pkm node is an rclpy LifecycleNode, as ros2_control's
controllers are, with the lifecycle_msgs services a user or a launcher drives it by.

- **unconfigured** after construction: only ``autostart`` (and the plant's participants) is
  read; the lifecycle services exist, and the node's liveliness is announced and its peers'
  watched (`ManagedNode.watch`).
- **configure**: the node reads and checks its parameters, builds its core objects and
  creates its publishers, subscriptions and timers (the recorder opens its bag): what the
  constructor of a plain node did. A refused parameter fails the transition, with its one-line
  reason in ``configure_error`` and the node's log, and leaves nothing created.
- **activate**: the node takes part in the loop: the plant steps, a controller answers
  states, the trajectory streams, the recorder lets the run start. Inactive, it publishes
  nothing of the loop (a controller deactivated mid-run stops commanding, and the plant ends
  the run on its ``command_timeout_s``).
- **cleanup**: everything configure created is destroyed (the recorder closes its bag);
  configure may run again, with the parameters as they are then.
- **shutdown**: from any state; a node spun by ``spin_node`` then exits.

``autostart`` (default true) configures and activates at construction, so ``ros2 run`` and
the containers start a node as before; the graph runners start ours with ``autostart:
false`` and drive the transitions through the services (`LifecycleDriver`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from typing import Any

from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.node import Node
from rclpy.task import Future

from pkm_ros.core.errors import ConfigError, PkmError
from pkm_ros.nodes.parameters import declare

SUCCESS = TransitionCallbackReturn.SUCCESS
FAILURE = TransitionCallbackReturn.FAILURE
# what `LifecycleDriver.bring_up` asks every node for, one transition for all after the other
BRING_UP = ("configure", "activate")
# the state each transition (by its label) ends in
_GOALS = {"configure": "inactive", "activate": "active", "deactivate": "inactive",
          "cleanup": "unconfigured", "shutdown": "finalized"}
# [s] how long a lifecycle request goes unanswered before it is asked again
RESEND_AFTER_S = 0.25


class ManagedNode(LifecycleNode):
    """A pkm node under the ROS 2 lifecycle (see the module docstring).

    Subclasses implement `configure` (what their constructor did) and may extend
    `activate`, `deactivate` and `cleanup`; they read ``self.active`` where the loop must
    wait for activation.

    Attributes:
        done: Completed when the node's part of the run is over (or at shutdown): what
            ``spin_node`` spins until.
        active: The node is in the active state.
        configure_error: Why the last configure failed, if it did.
    """

    def __init__(self, name: str, **kwargs: Any) -> None:
        super().__init__(name, **kwargs)
        self.done: Future = Future()
        self.active = False
        self.configured = False
        self.configure_error: PkmError | None = None
        self._created: list[tuple[Any, Any]] = []
        self._raising = False  # bring_up raises the refusal: whoever catches it says it
        self.watch()
        if declare(self, "autostart", True):
            self.bring_up()

    def bring_up(self) -> None:
        """Configure and activate now (``autostart``).

        Raises:
            PkmError: Configure failed: its reason.
        """
        self._raising = True
        try:
            configured = self.trigger_configure() == SUCCESS
        finally:
            self._raising = False
        if not configured:
            raise self.configure_error or ConfigError(f"{self.get_name()}: configure failed")
        self.trigger_activate()

    def watch(self) -> None:
        """Announce this node's liveliness and watch its peers' (`announce_and_watch`): from
        construction on, whatever the state, since DDS takes up to a lease to tell a new
        writer alive and the run waits for that (at configure it cost 2 s a start)."""

    def configure(self) -> None:
        """Read and check the parameters, build, create the node's entities."""
        raise NotImplementedError

    def activate(self) -> None:
        """Join the loop (``self.active`` is already true)."""

    def deactivate(self) -> None:
        """Leave the loop (``self.active`` is already false)."""

    def cleanup(self) -> None:
        """Release what is not an rclpy entity (the recorder's bag); they go after it."""

    # -- the lifecycle callbacks ---------------------------------------------------------------
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        before = self._entities()
        self.configure_error = None
        try:
            self.configure()
        except PkmError as error:
            self.configure_error = error
            if not self._raising:
                self.get_logger().error(str(error))
            self._destroy(e for e in self._entities() if e not in before)
            return FAILURE
        self._created = [e for e in self._entities() if e not in before]
        self.configured = True
        return SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = True
        self.activate()
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.active = False
        self.deactivate()
        return SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        self.cleanup()
        self._destroy(self._created)
        self._created = []
        self.configured = False
        return SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        if self.active:
            self.active = False
            self.deactivate()
        if not self.done.done():
            self.done.set_result(None)
        return SUCCESS

    def _entities(self) -> list[tuple[Any, Any]]:
        """(destroy method, entity) of everything the node holds besides its lifecycle
        services and parameter services (created before configure)."""
        return [(destroy, entity) for entities, destroy in (
            (self.publishers, self.destroy_publisher),
            (self.subscriptions, self.destroy_subscription),
            (self.timers, self.destroy_timer), (self.clients, self.destroy_client),
            (self.services, self.destroy_service))
            for entity in entities]

    @staticmethod
    def _destroy(entities: Iterable[tuple[Any, Any]]) -> None:
        for destroy, entity in list(entities):
            destroy(entity)


class LifecycleDriver:
    """Drives other nodes' transitions through their lifecycle_msgs services
    (``/<node>/change_state``, ``/<node>/get_state``), as a launcher or a user does.

    Args:
        node: The node the service clients belong to.
        spin_once: Spins its executor once, for at most the given time [s].
        gone: Why the node being driven can no longer answer (its process died), or None.
    """

    def __init__(self, node: Node, spin_once: Callable[[float], None],
                 gone: Callable[[str], str | None] = lambda name: None) -> None:
        self._node = node
        self._spin_once = spin_once
        self._gone = gone
        self._clients: dict[tuple[str, type], Any] = {}

    def _call(self, name: str, service: type, request: Any, what: str, timeout_s: float,
              on_silence: Callable[[], Any] = lambda: None) -> Any:
        """The response of node ``name``'s ``service`` to ``request``. A request unanswered
        for RESEND_AFTER_S is sent again, unless ``on_silence`` returns a response instead: a
        client that has just seen the service can lose its first request (its writer not yet
        matched by the server: measured here after an earlier graph in the same process)."""
        key = (name, service)
        if key not in self._clients:
            suffix = "change_state" if service is ChangeState else "get_state"
            self._clients[key] = self._node.create_client(service, f"/{name}/{suffix}")
        client = self._clients[key]
        deadline = time.monotonic() + timeout_s
        future, sent_at = None, 0.0
        while future is None or not future.done():
            gone = self._gone(name)
            if gone is not None:
                raise ConfigError(f"{name}: {gone} before its {what}")
            now = time.monotonic()
            if now > deadline:
                raise ConfigError(f"{name}: no answer to {what} within {timeout_s:g} s")
            if future is not None and now - sent_at > RESEND_AFTER_S:
                answer = on_silence()
                if answer is not None:
                    return answer
                future = None
            if future is None and client.service_is_ready():
                future, sent_at = client.call_async(request), now
            self._spin_once(0.02)
        return future.result()

    def transition(self, name: str, transition: str, timeout_s: float = 30.0) -> bool:
        """Ask node ``name`` for ``transition`` (configure, activate, deactivate, cleanup,
        shutdown); whether it succeeded (the node is in the transition's goal state: a
        request asked again after a lost response finds it there).

        Raises:
            ConfigError: Its service did not answer within ``timeout_s``, or it is gone.
        """
        goal = _GOALS[transition]
        # by label: rclpy answers an unavailable label with success false, while an
        # unavailable id raises in its service callback and kills the node
        request = ChangeState.Request(transition=Transition(label=transition))

        def reached() -> Any:
            return ChangeState.Response(success=True) \
                if self.state(name, timeout_s) == goal else None

        if self._call(name, ChangeState, request, transition, timeout_s, reached).success:
            return True
        return self.state(name, timeout_s) == goal

    def state(self, name: str, timeout_s: float = 30.0) -> str:
        """The label of node ``name``'s current state (``unconfigured``, ``active``, ...)."""
        response = self._call(name, GetState, GetState.Request(), "get_state", timeout_s)
        return str(response.current_state.label)

    def bring_up(self, names: Iterable[str], timeout_s: float = 30.0
                 ) -> tuple[str, str] | None:
        """Configure every node of ``names``, then activate each, in that order (the plant
        last: its activation starts the loop); the first refusal, as (node, transition), or
        None."""
        names = tuple(names)
        for transition in BRING_UP:
            for name in names:
                if not self.transition(name, transition, timeout_s):
                    return name, transition
        return None
