"""PsmModel (Pinocchio, mimic=True) against independent references.

References: the same URDF loaded with mimic=False and reduced by a G parsed from its XML
(tests/reduced_reference.py); finite differences of FK and of the Jacobian; identities between
the dynamics terms (gravity = rnea(q, 0, 0), M e_i = rnea(q, 0, e_i) - g, ...).

Tolerances: 1e-10 for the reduction identities (they hold to ~1e-14); finite differences with
a central step h = 1e-6 to 1e-7 (truncation ~h^2, rounding ~1e-16 / h); 1e-12 for pure
algebraic identities on the same model.
"""

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from psm_model import DimensionError, InvalidChoiceError, InvalidValueError, UnknownFrameError, UnknownJointError, load_model
from psm_model.lie import log_rotation, skew
from reduced_reference import ReducedReference

MODELS = ["full", "simplified"]
FRAMES = ["tool_tip_link", "wrist_yaw_link", "insertion_link", "yaw_link"]
REFERENCES = ["LOCAL", "WORLD", "LOCAL_WORLD_ALIGNED"]
STATES = 25


def _reference(psm, gravity=(0.0, 0.0, -9.81)):
    return ReducedReference(psm.urdf_path, psm.joint_names, gravity)


def _states(psm, rng, count=STATES):
    q = psm.random_configuration(rng, count)
    v = rng.normal(scale=1.0, size=(count, psm.nv))
    a = rng.normal(scale=2.0, size=(count, psm.nv))
    return q, v, a


# --------------------------------------------------------------------------- dynamics
@pytest.mark.parametrize("model", MODELS)
def test_rnea_equals_the_reduced_full_tree(psm_loader, model, rng):
    psm = psm_loader(model, "400006")
    ref = _reference(psm)
    for q, v, a in zip(*_states(psm, rng)):
        assert_close(psm.rnea(q, v, a), ref.rnea(q, v, a), atol=1e-10, what=f"{model} rnea vs G^T tau_full")


def test_batched_rnea_equals_rnea(full_psm, rng):
    q, v, a = _states(full_psm, rng, 40)
    expected = np.array([full_psm.rnea(*state) for state in zip(q, v, a)])
    assert_close(full_psm.rnea(q, v, a), expected, atol=1e-12, what="rnea on an (N, 7) batch")
    psm = load_model("full", params="rbe501")  # as full_psm
    for threads in (1, 2):
        psm.threads = threads
        assert_close(psm.rnea(q, v, a), expected, atol=1e-12, what=f"batched rnea, {threads} threads")


@pytest.mark.parametrize("model", MODELS)
def test_mass_matrix_positive_definite_and_reduced(psm_loader, model, rng):
    psm = psm_loader(model, "400006")
    ref = _reference(psm)
    for q in psm.random_configuration(rng, STATES):
        M = psm.mass_matrix(q)
        assert np.linalg.eigvalsh(M).min() > 0, f"M not positive definite at q={q}"
        assert_close(M, ref.mass_matrix(q), atol=1e-10, what=f"{model} M vs G^T M_full G")


@pytest.mark.parametrize("model", MODELS)
def test_mass_matrix_columns_are_rnea_accelerations(psm_loader, model, rng):
    psm = psm_loader(model, "400006")
    for q in psm.random_configuration(rng, 10):
        g = psm.gravity_torque(q)
        columns = np.array([psm.rnea(q, np.zeros(7), e) - g for e in np.eye(7)]).T
        assert_close(psm.mass_matrix(q), columns, atol=1e-12, what="M e_i = rnea(q, 0, e_i) - g")


@pytest.mark.parametrize("model", MODELS)
def test_gravity_and_nonlinear_effects_are_rnea(psm_loader, model, rng):
    psm = psm_loader(model, "400006")
    zero = np.zeros(7)
    for q, v, _ in zip(*_states(psm, rng)):
        assert_close(psm.gravity_torque(q), psm.rnea(q, zero, zero), atol=1e-12, what="g = rnea(q, 0, 0)")
        assert_close(psm.nonlinear_effects(q, v), psm.rnea(q, v, zero), atol=1e-12, what="h = rnea(q, v, 0)")


def test_gravity_torque_is_the_gradient_of_potential_energy(full_psm, rng):
    """g(q) = dV/dq with V = -m_total g . c(q); c from pin.centerOfMass (exact on mimic models)."""
    mass = full_psm.total_mass()
    gravity = full_psm.gravity

    def potential(q):
        com = pin.centerOfMass(full_psm.model, full_psm.model.createData(), q)
        return -mass * float(gravity @ com)

    h = 1e-6
    for q in full_psm.random_configuration(rng, 5):
        numeric = np.array([(potential(q + h * e) - potential(q - h * e)) / (2 * h) for e in np.eye(7)])
        assert_close(full_psm.gravity_torque(q), numeric, atol=1e-7, what="g = dV/dq (central differences)")


@pytest.mark.parametrize("model", MODELS)
def test_forward_dynamics_inverts_rnea(psm_loader, model, rng):
    psm = psm_loader(model, "400006")
    for q, v, a in zip(*_states(psm, rng)):
        tau = psm.rnea(q, v, a)
        assert_close(psm.forward_dynamics(q, v, tau), a, atol=1e-8, rtol=1e-8, what="fd(q, v, rnea(q, v, a)) = a")
        a_fd = psm.forward_dynamics(q, v, tau + 1.0)
        assert_close(psm.rnea(q, v, a_fd), tau + 1.0, atol=1e-9, what="rnea(q, v, fd(q, v, tau)) = tau")


def test_kinetic_energy_equals_the_full_tree(full_psm, rng):
    ref = _reference(full_psm)
    for q, v, _ in zip(*_states(full_psm, rng, 10)):
        assert_close(full_psm.kinetic_energy(q, v), ref.kinetic_energy(q, v), atol=1e-12, rtol=1e-12,
                     what="1/2 v^T M v vs computeKineticEnergy on the full tree")


@pytest.mark.parametrize("model", MODELS)
def test_coriolis_matrix(psm_loader, model, rng):
    """C v + g = h, C = G^T C_full G, and dM/dt - 2 C is skew-symmetric (dM/dt by differences)."""
    psm = psm_loader(model, "400006")
    ref = _reference(psm)
    h = 1e-6
    for q, v, _ in zip(*_states(psm, rng, 10)):
        C = psm.coriolis_matrix(q, v)
        assert_close(C @ v + psm.gravity_torque(q), psm.nonlinear_effects(q, v), atol=1e-10, what="C v + g = h")
        assert_close(C, ref.coriolis_matrix(q, v), atol=1e-10, what="C vs G^T C_full G")
        M_dot = (psm.mass_matrix(q + h * v) - psm.mass_matrix(q - h * v)) / (2 * h)
        N = M_dot - 2 * C
        assert_close(N, -N.T, atol=1e-6, what="dM/dt - 2C skew-symmetric")


# --------------------------------------------------------------------------- gravity
def test_default_gravity():
    psm = load_model("full")
    assert_close(psm.gravity, [0.0, 0.0, -9.81], atol=0, what="default gravity in rcm_link")


@pytest.mark.parametrize("model", MODELS)
def test_gravity_is_settable_and_reaches_every_algorithm(model, rng):
    psm = load_model(model)
    _ = psm.full_model  # built before the change: it must follow the setter too
    tilted = np.array([1.5, -4.0, -8.6])
    psm.gravity = tilted
    assert_close(psm.gravity, tilted, atol=0, what="gravity after setting")
    assert_close(psm.full_model.gravity.linear, tilted, atol=0, what="full tree gravity after setting")
    ref = _reference(psm, gravity=tilted)
    for q, v, a in zip(*_states(psm, rng, 10)):
        assert_close(psm.rnea(q, v, a), ref.rnea(q, v, a), atol=1e-10, what="rnea with tilted gravity")
        assert_close(psm.gravity_torque(q), ref.rnea(q, 0 * v, 0 * a), atol=1e-10, what="g with tilted gravity")
        C = psm.coriolis_matrix(q, v)
        assert_close(C @ v + psm.gravity_torque(q), psm.nonlinear_effects(q, v), atol=1e-10, what="C v + g = h")
    q, v, a = _states(psm, rng, 8)
    expected = np.array([psm.rnea(*state) for state in zip(q, v, a)])
    assert_close(psm.rnea(q, v, a), expected, atol=1e-12, what="batched rnea with tilted gravity")
    psm.gravity = np.zeros(3)
    assert_close(psm.gravity_torque(q[0]), np.zeros(7), atol=0, what="g with zero gravity")
    other = load_model(model, gravity=tilted)
    assert_close(other.rnea(q[0], v[0], a[0]), ref.rnea(q[0], v[0], a[0]), atol=1e-10, what="gravity= argument")


def test_bad_gravity_is_rejected():
    psm = load_model("simplified")
    with pytest.raises(DimensionError, match="gravity"):
        psm.gravity = [0.0, -9.81]
    with pytest.raises(InvalidValueError, match="gravity"):
        psm.gravity = [0.0, np.nan, -9.81]
    assert_close(psm.gravity, [0, 0, -9.81], atol=0, what="gravity unchanged after a refused value")


# --------------------------------------------------------------------------- kinematics
@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("reference", REFERENCES)
def test_frame_jacobian_equals_the_reduced_full_tree(psm_loader, model, reference, rng):
    psm = psm_loader(model, "400006")
    ref = _reference(psm)
    for q in psm.random_configuration(rng, 10):
        for frame in FRAMES:
            J = psm.frame_jacobian(q, frame, reference)
            assert J.shape == (6, 7)
            assert_close(J, ref.frame_jacobian(q, frame, getattr(pin.ReferenceFrame, reference)), atol=1e-12,
                         what=f"{model} {frame} {reference} J vs J_full G")


@pytest.mark.parametrize("model", MODELS)
def test_frame_jacobian_equals_finite_differences_of_fk(psm_loader, model, rng):
    """Columns of LOCAL_WORLD_ALIGNED: (dp/dq_i, log(R(q + h e_i) R(q - h e_i)^T) / 2h); LOCAL
    and WORLD are its transforms (R^T blocks; linear part + p x w)."""
    psm = psm_loader(model, "400006")
    h = 1e-6
    for q in psm.random_configuration(rng, 8):
        for frame in FRAMES:
            numeric = np.zeros((6, 7))
            for i, e in enumerate(np.eye(7)):
                plus, minus = psm.forward_kinematics(q + h * e, frame), psm.forward_kinematics(q - h * e, frame)
                numeric[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
                numeric[3:, i] = log_rotation(plus[:3, :3] @ minus[:3, :3].T) / (2 * h)
            pose = psm.forward_kinematics(q, frame)
            R, p = pose[:3, :3], pose[:3, 3]
            local = np.vstack([R.T @ numeric[:3], R.T @ numeric[3:]])
            world = np.vstack([numeric[:3] + skew(p) @ numeric[3:], numeric[3:]])
            for reference, expected in (("LOCAL_WORLD_ALIGNED", numeric), ("LOCAL", local), ("WORLD", world)):
                assert_close(psm.frame_jacobian(q, frame, reference), expected, atol=1e-8,
                             what=f"{model} {frame} {reference} J vs differences of FK")


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("reference", REFERENCES)
def test_jacobian_time_variation_equals_finite_differences(psm_loader, model, reference, rng):
    psm = psm_loader(model, "400006")
    h = 1e-6
    for q, v, _ in zip(*_states(psm, rng, 8)):
        for frame in FRAMES:
            numeric = (psm.frame_jacobian(q + h * v, frame, reference)
                       - psm.frame_jacobian(q - h * v, frame, reference)) / (2 * h)
            assert_close(psm.frame_jacobian_time_variation(q, v, frame, reference), numeric, atol=1e-8,
                         what=f"{model} {frame} {reference} dJ/dt vs differences of J")


def test_forward_kinematics_batch_and_every_frame(full_psm, rng):
    ref = _reference(full_psm)
    q = full_psm.random_configuration(rng, 12)
    for frame in full_psm.link_names:
        batch = full_psm.forward_kinematics(q, frame)
        assert batch.shape == (12, 4, 4)
        for k in range(len(q)):
            assert_close(batch[k], ref.frame_pose(q[k], frame), atol=1e-12, what=f"{frame} FK vs full tree")


# --------------------------------------------------------------------------- names and checks
def test_prefixed_model_resolves_unprefixed_names(rng):
    psm = load_model("full", prefix="PSM1_")
    plain = load_model("full")
    assert psm.joint_names == tuple("PSM1_" + name for name in plain.joint_names)
    assert all(name.startswith("PSM1_") for name in psm.link_names)
    assert psm.frame_id("tool_tip_link") == psm.frame_id("PSM1_tool_tip_link")
    assert psm.joint_index("insertion") == 2 == psm.joint_index("PSM1_insertion")
    q = psm.random_configuration(rng)
    assert_close(psm.forward_kinematics(q), plain.forward_kinematics(q), atol=1e-14, what="prefixed FK")
    assert_close(psm.rnea(q, q, q), plain.rnea(q, q, q), atol=1e-12, what="prefixed rnea")


def test_unknown_names_raise_clear_errors(full_psm):
    q = np.zeros(7)
    for call in (lambda: full_psm.forward_kinematics(q, "no_such_link"),
                 lambda: full_psm.frame_jacobian(q, "no_such_link"),
                 lambda: full_psm.frame_jacobian_time_variation(q, q, "no_such_link"),
                 lambda: full_psm.frame_id("")):
        with pytest.raises(UnknownFrameError, match="tool_tip_link"):
            call()
    with pytest.raises(UnknownJointError, match="insertion"):
        full_psm.joint_index("elbow")
    with pytest.raises(UnknownFrameError):
        full_psm.forward_kinematics(q, 5)
    with pytest.raises(UnknownJointError):
        full_psm.joint_index(None)
    with pytest.raises(InvalidChoiceError, match="LOCAL_WORLD_ALIGNED"):
        full_psm.frame_jacobian(q, "tool_tip_link", "GLOBAL")


@pytest.mark.parametrize("bad, error", [(np.zeros(6), DimensionError), (np.zeros((2, 3)), DimensionError),
                                        ([0, 0, np.nan, 0, 0, 0, 0], InvalidValueError),
                                        ([np.inf] * 7, InvalidValueError)])
def test_bad_joint_vectors_raise_shape_or_value_errors(full_psm, bad, error):
    for call in (lambda: full_psm.forward_kinematics(bad), lambda: full_psm.rnea(bad, bad, bad),
                 lambda: full_psm.mass_matrix(bad), lambda: full_psm.gravity_torque(bad),
                 lambda: full_psm.frame_jacobian(bad)):
        with pytest.raises(error):
            call()


def test_mismatched_batch_sizes_are_refused(full_psm):
    with pytest.raises(DimensionError, match=r"batches of one size, got q \(3, 7\), v \(2, 7\), a \(3, 7\)"):
        full_psm.rnea(np.zeros((3, 7)), np.zeros((2, 7)), np.zeros((3, 7)))
    with pytest.raises(DimensionError, match="single samples or batches"):
        full_psm.rnea(np.zeros(7), np.zeros((1, 7)), np.zeros(7))


def test_limits_and_random_configurations(full_psm, rng):
    samples = full_psm.random_configuration(rng, 1000)
    assert full_psm.within_limits(samples).all()
    assert full_psm.within_limits(np.zeros(7))
    outside = np.zeros(7)
    outside[2] = -1e-3  # insertion below 0
    assert not full_psm.within_limits(outside)
    assert full_psm.within_limits(outside, tolerance=2e-3)
    assert full_psm.velocity_limits.shape == full_psm.effort_limits.shape == (7,)


@pytest.mark.parametrize("model", MODELS)
def test_total_mass(psm_loader, model):
    """rbe501: m1..m7 = 5 + 5 + 2 + 1 + 1 + 1 + 2 kg."""
    psm = psm_loader(model, "400006")
    assert_close(psm.total_mass(), 17.0, atol=1e-12, what="total mass")
    inertias = [psm.model.inertias[i].mass for i in range(1, psm.model.njoints)]
    assert_close(sum(inertias), 17.0, atol=1e-12, what="sum of joint-body masses")


def test_root_mean_square_matches_the_definition_and_does_not_overflow(rng):
    from psm_model._arrays import root_mean_square

    values = rng.normal(size=(40, 3))
    assert_close(root_mean_square(values), np.sqrt(np.mean(values ** 2, axis=0)), atol=1e-15, what="rms")
    assert_close(root_mean_square(np.array([3e200, -4e200])), 2.5e200 * np.sqrt(2.0), rtol=1e-15, atol=0,
                 what="rms of huge values")
    assert_close(root_mean_square(np.zeros((5, 2))), [0.0, 0.0], atol=0, what="rms of zeros")


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_a_non_finite_entry_anywhere_is_refused_by_the_fast_paths(full_psm, value):
    """rnea, gravity and nonlinear effects check their result, not their inputs, on one sample:
    every entry of q, v and a must still be refused, by name, whichever joint it is."""
    q0 = full_psm.random_configuration(np.random.default_rng(3))
    zero = np.zeros(full_psm.nv)
    calls = [(full_psm.rnea, 3), (full_psm.gravity_torque, 1), (full_psm.nonlinear_effects, 2)]
    for call, arity in calls:
        for which in range(arity):
            for joint in range(full_psm.nv):
                args = [q0.copy(), zero.copy(), zero.copy()][:arity]
                args[which][joint] = value
                with pytest.raises(InvalidValueError, match=rf"^{'qva'[which]} has non-finite entries"):
                    call(*args)
