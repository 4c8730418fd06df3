"""Hand-written product-of-exponentials kinematics and recursive Newton-Euler dynamics (numpy only).

Modules, one concept each:

- :mod:`~psm_model.lie`: skew, SO(3)/SE(3) exp (one screw or a chain's at once) and log, adjoint,
  Lie bracket, spatial inertia;
- :mod:`~psm_model.backends.poe.tree`: the rigid-body tree (parent indices, screws, home poses, inertias);
- :mod:`~psm_model.backends.poe.kinematics`: space/body FK, space/body/analytic Jacobians;
- :mod:`~psm_model.backends.poe.dynamics`: RNE, mass matrix, energies, on the full tree;
- :mod:`~psm_model.backends.poe.from_urdf`: the tree from a URDF parsed by yourdfpy (not Pinocchio);
- :mod:`~psm_model.backends.poe.coupling`: the mimic coupling ``q_full = G q + b`` by indexing (no BLAS);
- :mod:`~psm_model.backends.poe.model`: :class:`PoeModel`, the ``poe`` backend with mimic coupling;
- :mod:`~psm_model.backends.poe.report_models`: the RBE501 report's simplified and AMBF models.

Twists, wrenches and Jacobian rows are angular first (Lynch & Park); Pinocchio's are linear
first (see :mod:`psm_model.backends.poe.kinematics` for the mapping).
"""

from psm_model.backends.poe.tree import RigidBodyTree


def __getattr__(name):
    # PoeModel imports yourdfpy (slow to import): load it only when asked for, so that the
    # numpy kernels (psm_model.lie, used across the package) import on their own.
    if name == "PoeModel":
        from psm_model.backends.poe.model import PoeModel

        return PoeModel
    raise AttributeError(f"module 'psm_model.backends.poe' has no attribute {name!r}")


__all__ = ["PoeModel", "RigidBodyTree"]
