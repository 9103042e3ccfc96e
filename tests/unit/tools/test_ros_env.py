"""Run isolation: concurrent runs on one machine get different ROS domains."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from pkm_ros.core.errors import PkmError
from pkm_ros.tools import ros_env
from pkm_ros.tools.ros_env import DomainLease


def test_two_leases_get_different_domains(monkeypatch: pytest.MonkeyPatch) -> None:
    """While one lease is held, a second lease picks another domain and localhost discovery."""
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    first, second = DomainLease(), DomainLease()
    try:
        env_a, env_b = first.acquire(), second.acquire()
        assert env_a["ROS_DOMAIN_ID"] != env_b["ROS_DOMAIN_ID"]
        assert env_a["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    finally:
        first.release()
        second.release()


def test_user_domain_is_respected(monkeypatch: pytest.MonkeyPatch) -> None:
    """A ROS_DOMAIN_ID set by the user is kept and not overridden."""
    monkeypatch.setenv("ROS_DOMAIN_ID", "42")
    lease = DomainLease()
    assert "ROS_DOMAIN_ID" not in lease.acquire()
    assert lease.domain_id == 42
    lease.release()


def test_consecutive_leases_in_one_process_each_lock_their_domain(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """After a `with` lease ends, the environment is restored, so the next lease locks again."""
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    with DomainLease() as env:
        assert os.environ["ROS_DOMAIN_ID"] == env["ROS_DOMAIN_ID"]
    assert "ROS_DOMAIN_ID" not in os.environ
    second = DomainLease()
    assert "ROS_DOMAIN_ID" in second.acquire()
    second.release()


def test_domains_are_tried_in_random_order(monkeypatch: pytest.MonkeyPatch) -> None:
    """Leases taken and released one after another do not all land on the lowest free ID."""
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    seen = set()
    for _ in range(20):
        lease = DomainLease()
        lease.acquire()
        seen.add(lease.domain_id)
        lease.release()
    assert len(seen) > 1


def test_no_free_domain_is_a_clear_error(monkeypatch: pytest.MonkeyPatch,
                                         tmp_path: Path) -> None:
    """With every domain held, acquire raises a PkmError (the CLI's one-line error) that
    says so, naming the range."""
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    monkeypatch.setattr(ros_env, "_DOMAINS", range(1, 3))
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(tmp_path))  # private lock files
    held = [DomainLease(), DomainLease()]
    try:
        assert {int(lease.acquire()["ROS_DOMAIN_ID"]) for lease in held} == {1, 2}
        with pytest.raises(PkmError, match=r"no free ROS domain ID \(1-2\)"):
            DomainLease().acquire()
    finally:
        for lease in held:
            lease.release()
