"""Fixtures for the harness tests: a fake method, a tiny instance file, configs."""

from __future__ import annotations

import pytest

from tests.bench.fakes import fake_solve, register_fake, tiny_instance  # noqa: F401  (re-exported)


@pytest.fixture
def fake(monkeypatch):
    """Replace the harness's solve call by :func:`tests.bench.fakes.fake_solve`, and register the method ``fake``."""
    import rsbench.execute as execute

    monkeypatch.setattr(execute, "_solve", fake_solve)
    register_fake(monkeypatch)
    return fake_solve


@pytest.fixture
def instance_file(tmp_path):
    """A tiny instance saved as JSON; returns its path."""
    from rsbench.instances.io import save_instance

    path = tmp_path / "tiny.json"
    save_instance(tiny_instance(), path)
    return path
