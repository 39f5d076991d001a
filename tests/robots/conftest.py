"""Robot files registered by a test module stay in the registry for that module only."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from biped.robots import registry


@pytest.fixture(autouse=True, scope="module")
def _registry_as_found() -> Iterator[None]:
    """After each module, the registry holds again what the installed packages register."""
    yield
    registry._load.cache_clear()
