"""Shared fixtures: experiment variants, and a private ROS domain per test (no cross-talk)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

from pkm_ros.ros_env import DomainLease

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"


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


@pytest.fixture
def ros_domain() -> Iterator[int]:
    """A private ROS_DOMAIN_ID and localhost-only discovery for the test's duration."""
    saved = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    for key in saved:
        os.environ.pop(key, None)
    lease = DomainLease()
    os.environ.update(lease.acquire())
    try:
        assert lease.domain_id is not None
        yield lease.domain_id
    finally:
        lease.release()
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
