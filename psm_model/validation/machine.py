"""The machine a benchmark ran on: CPU, cores, memory, load, operating system, library versions, commit."""

from __future__ import annotations

import os
import platform
import subprocess
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pinocchio as pin


def _version(package: str):
    try:
        from importlib.metadata import version

        return version(package)
    except Exception:  # not installed, or no metadata
        return None


def machine_description(version: str, folder: Path) -> dict:
    """CPU, cores, load, operating system and library versions (``version``: psm_model's).

    The commit and whether ``psm_model`` has local changes are asked of git in ``folder``.
    """
    description = {
        "cpu": cpu_name(),
        "logical_cpus": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": _version("scipy"),
        "pinocchio": pin.__version__,
        "psm_model": version,
        "date_utc": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    memory = memory_gib()
    if memory is not None:
        description["memory_gib"] = memory
    description["thread_environment"] = {name: os.environ.get(name) for name in
                                         ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "OMP_WAIT_POLICY")}
    if hasattr(os, "getloadavg"):
        description["load_average_1min_at_start"] = round(os.getloadavg()[0], 2)
    try:
        import roboticstoolbox

        description["roboticstoolbox"] = roboticstoolbox.__version__
    except ImportError:
        description["roboticstoolbox"] = None
    description.update(git_state(folder))
    return description


def cpu_name() -> str:
    """The CPU's model name from /proc/cpuinfo, else what :mod:`platform` says."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return cpu


def memory_gib() -> float | None:
    """Total memory [GiB, one decimal] from /proc/meminfo (None where it cannot be read)."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal"):
                return round(int(line.split()[1]) / 2**20, 1)
    except (OSError, ValueError, IndexError):
        pass
    return None


def git_state(folder: Path) -> dict:
    """``git_commit`` (short) and ``psm_model_sources_modified`` as git in ``folder`` sees them ({} without git)."""
    state: dict = {}
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=folder,
                                capture_output=True, text=True, timeout=10)
        if commit.returncode == 0:
            state["git_commit"] = commit.stdout.strip()
            status = subprocess.run(["git", "status", "--porcelain", "--", "psm_model"],
                                    cwd=folder, capture_output=True, text=True, timeout=10)
            state["psm_model_sources_modified"] = bool(status.stdout.strip())
    except (OSError, subprocess.SubprocessError):
        pass
    return state
