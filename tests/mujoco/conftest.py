"""Fixtures of the MuJoCo tests.

This folder has no ``__init__.py`` on purpose: ``tests/`` is on ``sys.path`` (pyproject's
``pythonpath``), and a package ``tests/mujoco`` would shadow the real ``mujoco``.

``mujoco`` skips the test when MuJoCo is not installed, except under CI (``CI`` set), where
``.ci/run`` installs it and a missing MuJoCo is a failure.
"""

from __future__ import annotations

import os

import pytest


def _import_mujoco():
    try:
        import mujoco
    except ImportError:
        return None
    return mujoco if hasattr(mujoco, "MjModel") else None  # not a stray namespace package


@pytest.fixture(scope="session")
def mujoco():
    """The ``mujoco`` module (skip outside CI when it is missing, fail under CI)."""
    module = _import_mujoco()
    if module is None:
        if os.environ.get("CI"):
            pytest.fail("mujoco is not installed; CI must install '.[test,mujoco]'")
        pytest.skip("mujoco is not installed (pip install '.[mujoco]')")
    return module


@pytest.fixture(scope="session")
def mujoco_models(mujoco):
    """``mujoco_models(model, tool, prefix)`` -> a session-cached MujocoModel (do not mutate)."""
    from psm_model.backends.mujoco import MujocoModel

    cache = {}

    def load(model="full", tool="400006", prefix=""):
        key = (model, tool, prefix)
        if key not in cache:
            cache[key] = MujocoModel.from_variant(model, tool=tool, prefix=prefix, params="rbe501")  # as full_psm
        return cache[key]

    return load
