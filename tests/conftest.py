"""Shared fixtures and hypothesis settings."""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture(scope="module")
def scheduler():
    """A local dask cluster of 2 worker processes, one thread each, for one test module.

    Yields its scheduler's address; each module that asks for it gets its own cluster.
    """
    from biped.campaign import local_cluster

    with local_cluster(2) as cluster:
        yield cluster.scheduler_address
