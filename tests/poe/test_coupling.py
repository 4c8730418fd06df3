"""The mimic coupling by indexing (psm_model.backends.poe.coupling) and the batched screw exponentials.

References: the coupling against ``G q + b``, ``G v`` and ``G^T tau`` as matrix products,
with G taken from Pinocchio (``PsmModel.mimic_map``, built from Pinocchio's mimic joints) and
from random matrices; ``lie.exp_screws`` against Pinocchio's ``exp6``. The last test checks
that the poe backend's batched inverse dynamics runs on the calling thread only (no OpenBLAS
worker threads), by the threads' CPU time, not by timing.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from poe.support import poe_psm
from psm_model import lie
from psm_model.backends.poe.coupling import IndexCoupling


def test_psm_coupling_equals_pinocchios_mimic_map(full_psm, rng):
    G, b = full_psm.mimic_map.matrix, full_psm.mimic_map.offset
    coupling = IndexCoupling(G, b)
    assert coupling.one_source_per_row
    q = rng.uniform(-2.0, 2.0, size=(50, G.shape[1]))
    tau_full = rng.normal(size=(50, G.shape[0]))
    # G holds 0 and +-1 only: indexing and the products agree to the last bit
    assert_close(coupling.full_configuration(q), q @ G.T + b, atol=0.0, what="q_full")
    assert_close(coupling.full_rate(q), q @ G.T, atol=0.0, what="v_full")
    assert_close(coupling.reduce_effort(tau_full), tau_full @ G, atol=0.0, what="G^T tau_full")
    poe = poe_psm("full", "400006")
    assert poe.full_joint_names == full_psm.mimic_map.full_joint_names
    assert_close(poe.full_configuration(q), q @ G.T + b, atol=0.0, what="PoeModel.full_configuration batch")
    assert_close(poe.full_configuration(q[0]), q[0] @ G.T + b, atol=0.0, what="PoeModel.full_configuration single")


@pytest.mark.parametrize("one_per_row", [True, False])
def test_general_coupling_equals_matrix_products(rng, one_per_row):
    nb, nq = 9, 4
    if one_per_row:  # mimics with arbitrary multipliers, one zero row
        G = np.zeros((nb, nq))
        G[np.arange(nb), rng.integers(0, nq, nb)] = rng.uniform(-3.0, 3.0, nb)
        G[4] = 0.0
    else:  # several entries per row (not from URDF mimics, but allowed)
        G = rng.normal(size=(nb, nq)) * (rng.random((nb, nq)) < 0.6)
        G[0, :2] = (1.5, -0.5)
    b = rng.normal(size=nb)
    coupling = IndexCoupling(G, b)
    assert coupling.one_source_per_row == one_per_row
    q = rng.normal(size=(30, nq))
    tau_full = rng.normal(size=(30, nb))
    assert_close(coupling.full_configuration(q), q @ G.T + b, atol=1e-14, what="q_full")
    assert_close(coupling.full_rate(q), q @ G.T, atol=1e-14, what="v_full")
    assert_close(coupling.reduce_effort(tau_full), tau_full @ G, atol=1e-14, what="G^T tau_full")


def test_exp_screws_match_pinocchio_exp6(rng):
    axes = rng.normal(size=(3, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    screws = np.array([
        np.concatenate([axes[0], np.cross(-rng.normal(size=3), axes[0])]),  # revolute off the origin
        np.concatenate([np.zeros(3), axes[1]]),  # prismatic
        np.concatenate([axes[2], 0.3 * axes[2] + np.cross(-rng.normal(size=3), axes[2])]),  # with a pitch
    ])
    q = rng.uniform(-3.0, 3.0, size=(5, 3))
    poses = lie.exp_screws(screws, q)
    assert poses.shape == (5, 3, 4, 4)
    for n in range(5):
        for i, screw in enumerate(screws):
            expected = pin.exp6(pin.Motion(screw[3:] * q[n, i], screw[:3] * q[n, i])).homogeneous
            assert_close(poses[n, i], expected, atol=1e-13, what=f"exp of screw {i} at {q[n, i]}")
            assert_close(lie.exp_screw(screw, q[n, i]), poses[n, i], atol=0.0, what="exp_screw vs exp_screws")


def _cpu_ticks_by_thread() -> dict[str, int]:
    ticks = {}
    for tid in os.listdir("/proc/self/task"):
        try:
            fields = Path(f"/proc/self/task/{tid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:  # the thread ended
            continue
        ticks[tid] = int(fields[11]) + int(fields[12])  # utime + stime
    return ticks


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads per-thread CPU time from /proc")
def test_batched_inverse_dynamics_uses_no_worker_threads(rng):
    # OpenBLAS workers left spinning after a large matrix product stall Pinocchio's
    # rneaInParallel (docs/performance.md): the poe backend's batched RNE must not start them
    poe = poe_psm("full", "400006")
    q = poe.random_configuration(rng, 10000)
    v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
    poe.rnea(q, v, a)
    time.sleep(0.5)  # let threads started by earlier tests go idle
    main = str(os.getpid())
    before = _cpu_ticks_by_thread()
    for _ in range(8):
        poe.rnea(q, v, a)
    after = _cpu_ticks_by_thread()
    used = {tid: after[tid] - before.get(tid, 0) for tid in after}
    others = sum(ticks for tid, ticks in used.items() if tid != main)
    # before the fix the workers used about as much CPU as the calling thread
    assert others <= 1 + 0.1 * used[main], f"CPU ticks by thread during poe.rnea: {used} (main {main})"
