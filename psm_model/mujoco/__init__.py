"""MuJoCo: an MJCF writer (no mujoco needed), a MuJoCo-backed RobotModel and simulation plant.

- :func:`mjcf_text` / :func:`urdf_to_mjcf` write the MJCF (module :mod:`psm_model.mujoco.mjcf`);
- :class:`MujocoModel` (module :mod:`psm_model.mujoco.model`) and the plant
  (:mod:`psm_model.mujoco.plant`) need the optional ``mujoco`` package
  (``pip install 'psm-model[mujoco]'``) and are imported only when asked for.

See docs/mujoco.md.
"""

from psm_model.mujoco.mjcf import mjcf_text, urdf_to_mjcf


def available() -> bool:
    """Whether the optional ``mujoco`` package can be imported (the model and plant need it)."""
    try:
        import mujoco
    except ImportError:
        return False
    return hasattr(mujoco, "MjModel")


def __getattr__(name):
    # MujocoModel imports mujoco; load it only when asked for.
    if name == "MujocoModel":
        from psm_model.mujoco.model import MujocoModel

        return MujocoModel
    raise AttributeError(f"module 'psm_model.mujoco' has no attribute {name!r}")


__all__ = ["MujocoModel", "available", "mjcf_text", "urdf_to_mjcf"]
