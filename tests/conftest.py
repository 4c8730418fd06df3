"""Shared pytest fixtures for the psm-model test suite.

- Rendered URDFs go to a per-session temporary cache (``PSM_MODEL_CACHE`` is set when pytest
  starts, before any test module is imported), so the tests never write to ``~/.cache``;
  subprocesses started by tests inherit it.
- Models are loaded once per session: ``full_psm`` and ``simplified_psm`` (tool 400006), and
  ``psm_loader(model, tool)`` for any variant (cached).
- ``rng`` is a seeded ``numpy.random.Generator`` (seed fixed per test, from its node id).
- ``official_urdf`` is the official dVRK PSM URDF under ``<repo>/../shared/reference``; tests
  that use it are skipped with a reason when that folder is absent.

Shared numerical assertions live in ``tests/helpers.py`` (``from helpers import assert_close``;
this folder is on ``sys.path`` because it holds this conftest and no ``__init__.py``).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zlib
from pathlib import Path

import numpy as np
import pytest

#: The repository root (the folder holding pyproject.toml).
REPO_ROOT = Path(__file__).resolve().parents[1]
#: Reference material shipped beside the repository, not in it.
SHARED_REFERENCE = REPO_ROOT.parent / "shared" / "reference"
OFFICIAL_URDF = SHARED_REFERENCE / "dvrk_model_PSM1_400006.urdf"

_SESSION_CACHE: str | None = None
_PREVIOUS_CACHE: str | None = None


def pytest_configure(config):
    """Point the URDF cache at a fresh temporary folder for the whole session."""
    global _SESSION_CACHE, _PREVIOUS_CACHE
    _PREVIOUS_CACHE = os.environ.get("PSM_MODEL_CACHE")
    _SESSION_CACHE = tempfile.mkdtemp(prefix="psm-model-test-cache-")
    os.environ["PSM_MODEL_CACHE"] = _SESSION_CACHE


def pytest_unconfigure(config):
    """Remove the session cache and restore the environment."""
    if _SESSION_CACHE is not None:
        shutil.rmtree(_SESSION_CACHE, ignore_errors=True)
    if _PREVIOUS_CACHE is None:
        os.environ.pop("PSM_MODEL_CACHE", None)
    else:
        os.environ["PSM_MODEL_CACHE"] = _PREVIOUS_CACHE


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def cache_dir() -> Path:
    """The session's URDF cache folder (``$PSM_MODEL_CACHE``)."""
    return Path(os.environ["PSM_MODEL_CACHE"])


@pytest.fixture
def rng(request) -> np.random.Generator:
    """A generator seeded from the test's node id: reproducible, different per test."""
    return np.random.default_rng(zlib.crc32(request.node.nodeid.encode()))


_MODELS: dict[tuple[str, str], object] = {}


def _load(model: str, tool: str):
    from psm_model import load_model

    key = (model, str(tool))
    if key not in _MODELS:
        # the report's set, by name: the cross-checks and the report's figures are on it (the
        # identified default, wpi2018, has tests of its own: tests/identification/test_wpi2018.py)
        _MODELS[key] = load_model(model, tool=str(tool), params="rbe501")
    return _MODELS[key]


@pytest.fixture(scope="session")
def psm_loader():
    """``psm_loader(model, tool)`` -> a session-cached PsmModel (the rbe501 set, default gravity).

    Tests that change a model's state (e.g. its gravity) must load their own instead.
    """
    return _load


@pytest.fixture(scope="session")
def full_psm():
    """The full (parallelogram) model with tool 400006, shared by the session; do not mutate."""
    return _load("full", "400006")


@pytest.fixture(scope="session")
def simplified_psm():
    """The simplified (serial) model with tool 400006, shared by the session; do not mutate."""
    return _load("simplified", "400006")


@pytest.fixture(scope="session")
def official_urdf() -> Path:
    """The official dVRK PSM1 URDF (skips the test when the reference folder is absent)."""
    if not OFFICIAL_URDF.is_file():
        pytest.skip(f"reference URDF not available: {OFFICIAL_URDF} (needs ../shared/reference beside the repo)")
    return OFFICIAL_URDF
