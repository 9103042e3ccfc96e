"""Shared fixtures: experiment variants, and a private ROS domain per test (no cross-talk)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from pkm_ros.tools.ros_env import DomainLease

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"
ROS_ENV = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")


@pytest.fixture
def write_experiment(tmp_path: Path):
    """Write a variant of a config/experiments YAML with some fields replaced; return its path."""

    def write(base: str, name: str | None = None, **changes: object) -> Path:
        data = yaml.safe_load((CONFIG / "experiments" / f"{base}.yaml").read_text())
        data.update(changes)
        path = tmp_path / f"{name or base}.yaml"
        path.write_text(yaml.safe_dump(data))
        return path

    return write


@contextlib.contextmanager
def _private_domain() -> Iterator[int]:
    """Lease a free ROS domain with localhost-only discovery, ignoring the caller's settings."""
    # A ROS_DOMAIN_ID set by the user would be kept by DomainLease, shared by every test.
    saved = {key: os.environ.pop(key, None) for key in ROS_ENV}
    try:
        with DomainLease() as env:
            yield int(env["ROS_DOMAIN_ID"])
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@pytest.fixture
def ros_domain() -> Iterator[int]:
    """A private ROS_DOMAIN_ID and localhost-only discovery for the test's duration."""
    with _private_domain() as domain_id:
        yield domain_id


@pytest.fixture(scope="module")
def module_ros_domain() -> Iterator[int]:
    """The same for a whole module, for module-scoped fixtures that run nodes."""
    with _private_domain() as domain_id:
        yield domain_id
