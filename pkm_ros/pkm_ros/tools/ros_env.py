"""Run isolation: a private ROS_DOMAIN_ID per run and localhost-only discovery.

Imports no rclpy: it must run before rclpy initialises (the environment is read at init).
"""

from __future__ import annotations

import fcntl
import os
import random
import tempfile
from pathlib import Path
from typing import IO

from pkm_ros.core.errors import PkmError

# Domain IDs 0-101 map to valid UDP ports on every platform; 0 is the ROS default, left free.
_DOMAINS = range(1, 102)
# The OS's entropy, not the module's shared generator: a process that seeds `random` (a test,
# a simulation) must not make every run try the domains in the same order.
_ORDER = random.SystemRandom()


class DomainLease:
    """Holds an flock on one domain ID so concurrent runs on this machine never share one."""

    def __init__(self, unset_domain: int | None = None) -> None:
        """``unset_domain``: the domain to use when the user set none (instead of a free
        private one), for a run that must meet nodes the user started themselves."""
        self.unset_domain = unset_domain
        self.domain_id: int | None = None
        self._lock: IO[str] | None = None
        self._saved: dict[str, str | None] = {}

    def acquire(self) -> dict[str, str]:
        """Pick the run's environment: the user's ROS_DOMAIN_ID if set, else a free one.

        Returns:
            The variables to set in this process and in every node process.
        """
        env: dict[str, str] = {}
        if "ROS_AUTOMATIC_DISCOVERY_RANGE" not in os.environ:
            env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        user = os.environ.get("ROS_DOMAIN_ID")
        if user:
            self.domain_id = int(user)
            return env
        if self.unset_domain is not None:
            self.domain_id = self.unset_domain
            env["ROS_DOMAIN_ID"] = str(self.unset_domain)
            return env
        lock_dir = Path(tempfile.gettempdir())
        # Random order: the lock files only exclude runs that see this temp directory; other
        # sandboxes on the host (another /tmp, other tools) take the low IDs first.
        for domain in _ORDER.sample(_DOMAINS, len(_DOMAINS)):
            handle = open(lock_dir / f"pkm-ros-domain-{domain}.lock", "w")  # noqa: SIM115
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                handle.close()
                continue
            self._lock = handle
            self.domain_id = domain
            env["ROS_DOMAIN_ID"] = str(domain)
            return env
        raise PkmError(f"no free ROS domain ID ({_DOMAINS.start}-{_DOMAINS.stop - 1}) on "
                           "this machine: too many concurrent runs")

    def release(self) -> None:
        """Free the domain ID."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def __enter__(self) -> dict[str, str]:
        env = self.acquire()
        self._saved = {key: os.environ.get(key) for key in env}
        os.environ.update(env)
        return env

    def __exit__(self, *exc: object) -> None:
        # Restore the environment: a later lease in this process must not mistake this
        # run's domain for one the user chose (and skip the lock).
        for key, value in self._saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        self.release()
