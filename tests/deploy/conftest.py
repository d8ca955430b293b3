"""Fixtures for the deployment and reliability tests (helpers in deploy_support.py)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from deploy_support import Server, running


@pytest.fixture(scope="module")
def server() -> Iterator[Server]:
    """One shared server for the tests of a module that do not change its settings (a 64 MiB cache)."""
    with running(env={"PPJ_CACHE_BYTES": str(64 << 20)}) as s:
        yield s
