"""Shared fixtures of the Ray tests (``bash bindings/run-ray-tests.sh``): one local Ray
cluster per test session, for every test that takes ``ray_cluster``."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

#: Logical CPUs of the test cluster: this 2-core machine's, and enough for PPO's two env
#: runners (one CPU each; the learner runs in the test process).
NUM_CPUS = 2


@pytest.fixture(scope="session")
def ray_cluster() -> Iterator[dict[str, Any]]:
    """A local Ray cluster (``ray.init(num_cpus=2)``, no dashboard) for the whole session,
    shut down at its end. Yields the address information ``ray.init`` returns as a dict
    (``address``, ``node_id``, ...)."""
    import ray

    if ray.is_initialized():  # a test that started its own must not leak into the others
        ray.shutdown()
    context = ray.init(
        num_cpus=NUM_CPUS,
        include_dashboard=False,
        namespace="throwlab-tests",
        configure_logging=True,
        logging_level="warning",
    )
    try:
        yield dict(context.address_info)
    finally:
        ray.shutdown()
