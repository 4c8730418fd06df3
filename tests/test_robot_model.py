"""One conformance suite for every RobotModel implementation (psm_model.backends).

Each backend is checked against the protocol's contract (names, shapes, the one batching rule,
errors) and against identities that need no other backend (nonLinearEffects == rnea(q, v, 0),
M a == rnea(q, 0, a) - g, fd(rnea) == a, C v == h - g, dM/dt - 2C skew, 1/2 v^T M v); then
the backends are compared with each other sample by sample. A new backend joins by adding a
loader to BACKEND_LOADERS.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from psm_model import DimensionError, InvalidChoiceError, InvalidValueError, UnknownFrameError, load_model
from psm_model.constants import PSM_JOINTS, ROOT_FRAME, TIP_FRAME
from psm_model.backends import BACKENDS, RobotModel, mujoco_available

VARIANTS = ("full", "simplified")
SAMPLES = 6


def _load(backend: str, variant: str, prefix: str = ""):
    return load_model(variant, prefix=prefix, backend=backend, params="rbe501")


#: Every registered backend, through the registry; an optional one whose package is missing skips.
BACKEND_LOADERS = {name: (lambda variant, prefix="", name=name: _load(name, variant, prefix)) for name in BACKENDS}
_MISSING = {"mujoco": not mujoco_available()}


def _backend_param(*values):
    backend = values[0]
    return pytest.param(values if len(values) > 1 else backend, id="-".join(values),
                        marks=pytest.mark.skipif(_MISSING.get(backend, False),
                                                 reason=f"the {backend} backend needs pip install 'psm-model[{backend}]'"))


@pytest.fixture(scope="module", params=[_backend_param(b, v) for b in BACKEND_LOADERS for v in VARIANTS])
def model(request):
    backend, variant = request.param
    return BACKEND_LOADERS[backend](variant)


@pytest.fixture(scope="module", params=VARIANTS)
def reference(request):
    """The Pinocchio model, the reference the other backends are compared with."""
    return load_model(request.param, params="rbe501")


def _states(model, rng, count=SAMPLES):
    q = model.random_configuration(rng, count)
    return q, rng.normal(size=(count, model.nv)), rng.normal(size=(count, model.nv))


def _scale(x) -> float:
    return max(1.0, float(np.abs(x).max()))


def test_names_sizes_and_limits(model):
    assert isinstance(model, RobotModel)
    assert model.backend in BACKENDS
    assert model.nq == model.nv == len(PSM_JOINTS)
    assert tuple(model.joint_names) == PSM_JOINTS
    assert tuple(model.joint_units) == ("rad", "rad", "m", "rad", "rad", "rad", "rad")
    assert {ROOT_FRAME, TIP_FRAME} <= set(model.link_names)
    assert model.mimic_map.matrix.shape[1] == model.nq
    assert model.lower_limits.shape == model.upper_limits.shape == (model.nq,)
    assert np.all(model.lower_limits < model.upper_limits)
    assert model.joint_index("insertion") == 2
    assert_close(model.gravity, [0.0, 0.0, -9.81], atol=0, what="default gravity")


def test_one_batching_rule(model, rng):
    """A (n,) argument gives an unbatched result; (N, n) a leading N axis equal to N single calls."""
    q, v, a = _states(model, rng)
    n = model.nv
    shapes = {
        "forward_kinematics": ((q,), (4, 4)),
        "frame_jacobian": ((q,), (6, n)),
        "rnea": ((q, v, a), (n,)),
        "mass_matrix": ((q,), (n, n)),
        "gravity_torque": ((q,), (n,)),
        "nonlinear_effects": ((q, v), (n,)),
        "coriolis_matrix": ((q, v), (n, n)),
        "forward_dynamics": ((q, v, a), (n,)),
    }
    for name, (args, shape) in shapes.items():
        method = getattr(model, name)
        batch = np.asarray(method(*args))
        assert batch.shape == (len(q),) + shape, name
        singles = np.array([method(*(x[k] for x in args)) for k in range(len(q))])
        assert singles.shape == batch.shape, name
        assert_close(batch, singles, atol=1e-12 * _scale(singles), what=f"{model.backend} {name}: batch vs single")
    energy = model.kinetic_energy(q, v)
    assert np.shape(energy) == (len(q),) and isinstance(model.kinetic_energy(q[0], v[0]), float)
    poses = model.link_poses(q)
    assert set(poses) == set(model.link_names)
    assert poses[TIP_FRAME].shape == (len(q), 4, 4) and model.link_poses(q[0])[TIP_FRAME].shape == (4, 4)
    assert_close(poses[TIP_FRAME], model.forward_kinematics(q, TIP_FRAME), atol=1e-14, what="link_poses vs FK")
    inside = model.within_limits(q)
    assert inside.shape == (len(q),) and inside.all() and model.within_limits(q[0]) is True


def test_results_do_not_alias_internal_buffers(model, rng):
    q, v, a = _states(model, rng, 2)
    first = [model.forward_kinematics(q[0]), model.frame_jacobian(q[0]), model.rnea(q[0], v[0], a[0]),
             model.mass_matrix(q[0]), model.gravity_torque(q[0]), model.nonlinear_effects(q[0], v[0])]
    kept = [x.copy() for x in first]
    model.forward_kinematics(q[1]), model.frame_jacobian(q[1]), model.rnea(q[1], v[1], a[1])
    model.mass_matrix(q[1]), model.gravity_torque(q[1]), model.nonlinear_effects(q[1], v[1])
    for x, y in zip(first, kept):
        assert_close(x, y, atol=0, what="a result changed by a later call")


def test_dynamics_identities(model, rng):
    q, v, a = _states(model, rng)
    zeros = np.zeros_like(v)
    tau = model.rnea(q, v, a)
    M = model.mass_matrix(q)
    g = model.gravity_torque(q)
    h = model.nonlinear_effects(q, v)
    s = _scale(tau)
    assert_close(M, np.swapaxes(M, 1, 2), atol=1e-13 * _scale(M), what="M symmetric")
    assert np.all(np.linalg.eigvalsh(M) > 0), "M positive definite"
    assert_close(h, model.rnea(q, v, zeros), atol=1e-12 * s, what="h = rnea(q, v, 0)")
    assert_close(g, model.rnea(q, zeros, zeros), atol=1e-12 * s, what="g = rnea(q, 0, 0)")
    assert_close(np.einsum("nij,nj->ni", M, a), model.rnea(q, zeros, a) - g, atol=1e-11 * s, what="M a = rnea(q, 0, a) - g")
    C = model.coriolis_matrix(q, v)
    assert_close(np.einsum("nij,nj->ni", C, v), h - g, atol=1e-11 * s, what="C v = h - g")
    # dM/dt along v by central differences (step 1e-6: truncation ~1e-12, rounding ~1e-10 relative)
    eps = 1e-6
    M_dot = (model.mass_matrix(q + eps * v) - model.mass_matrix(q - eps * v)) / (2 * eps)
    N = M_dot - 2 * C
    assert_close(N + np.swapaxes(N, 1, 2), 0.0, atol=1e-7 * _scale(M_dot), what="dM/dt - 2C skew-symmetric")
    assert_close(model.forward_dynamics(q, v, tau), a, atol=1e-8 * _scale(a), what="fd(q, v, rnea(q, v, a)) = a")
    assert_close(model.kinetic_energy(q, v), 0.5 * np.einsum("ni,nij,nj->n", v, M, v), atol=1e-12 * _scale(M),
                 what="kinetic energy = 1/2 v^T M v")


def test_gravity_is_settable(model, rng):
    q = model.random_configuration(rng, 3)
    down = model.gravity_torque(q)
    model.gravity = (0.0, 0.0, 9.81)
    try:
        assert_close(model.gravity_torque(q), -down, atol=1e-12 * _scale(down), what="reversed gravity")
    finally:
        model.gravity = (0.0, 0.0, -9.81)
    assert_close(model.gravity_torque(q), down, atol=0, what="gravity restored")


def test_jacobian_matches_finite_differences_of_fk(model, rng):
    q = model.random_configuration(rng)
    J = model.frame_jacobian(q, TIP_FRAME, "LOCAL_WORLD_ALIGNED")
    eps = 1e-7
    for j in range(model.nq):
        dq = np.zeros(model.nq)
        dq[j] = eps
        plus, minus = model.forward_kinematics(q + dq), model.forward_kinematics(q - dq)
        assert_close(J[:3, j], (plus[:3, 3] - minus[:3, 3]) / (2 * eps), atol=1e-7,
                     what=f"{model.backend} linear Jacobian column {j} vs FD")
        dR = (plus[:3, :3] - minus[:3, :3]) / (2 * eps) @ model.forward_kinematics(q)[:3, :3].T
        assert_close(J[3:, j], [dR[2, 1], dR[0, 2], dR[1, 0]], atol=1e-7, what=f"angular column {j} vs FD")


def test_errors_keep_their_meaning(model):
    n = model.nq
    with pytest.raises(DimensionError):
        model.rnea(np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1))
    with pytest.raises(DimensionError):
        model.rnea(np.zeros((3, n)), np.zeros((2, n)), np.zeros((3, n)))
    with pytest.raises(DimensionError):
        model.mass_matrix(np.zeros((2, 2, n)))
    with pytest.raises(UnknownFrameError):
        model.forward_kinematics(np.zeros(n), "elbow_link")
    with pytest.raises(InvalidChoiceError):
        model.frame_jacobian(np.zeros(n), TIP_FRAME, "GLOBAL")


def test_non_finite_inputs_are_refused(model):
    n = model.nq
    q = np.full(n, np.nan)
    for call in (lambda: model.forward_kinematics(q), lambda: model.rnea(q, q, q), lambda: model.mass_matrix(q)):
        with pytest.raises(InvalidValueError, match="non-finite"):
            call()


def test_overflowing_efforts_are_refused_not_returned(model):
    n = model.nq
    with pytest.raises(InvalidValueError, match="not finite"):
        model.rnea(np.zeros(n), np.full(n, 1e308), np.zeros(n))


@pytest.mark.parametrize("backend", [_backend_param(b) for b in BACKEND_LOADERS if b != "pinocchio"])
def test_backends_agree_with_pinocchio(backend, reference, rng):
    variant = "full" if reference.mimic_map.matrix.shape[0] > reference.nq else "simplified"
    other = BACKEND_LOADERS[backend](variant)
    q, v, a = _states(reference, rng, 20)
    for name, args, tol in (("forward_kinematics", (q,), 1e-13), ("frame_jacobian", (q,), 1e-12),
                            ("rnea", (q, v, a), 1e-10), ("mass_matrix", (q,), 1e-11),
                            ("gravity_torque", (q,), 1e-10), ("nonlinear_effects", (q, v), 1e-10),
                            ("forward_dynamics", (q, v, a), 1e-7)):
        expected = getattr(reference, name)(*args)
        assert_close(getattr(other, name)(*args), expected, atol=tol * _scale(expected),
                     what=f"{backend} vs pinocchio {variant}: {name}")
    assert_close(other.kinetic_energy(q, v), reference.kinetic_energy(q, v), atol=1e-11 * _scale(reference.kinetic_energy(q, v)),
                 what="kinetic energy")


@pytest.mark.parametrize("backend", [_backend_param(b) for b in BACKEND_LOADERS])
def test_prefixed_names(backend, rng):
    model = BACKEND_LOADERS[backend]("full", prefix="PSM1_")
    q = model.random_configuration(rng)
    assert_close(model.forward_kinematics(q, "tool_tip_link"), model.forward_kinematics(q, "PSM1_tool_tip_link"),
                 atol=0, what="frame names with and without the prefix")
    assert model.joint_index("pitch") == model.joint_index("PSM1_pitch") == 1
