"""Robot descriptions: the PSM xacro, its variants and parameter sets, the dVRK's meshes, other
PSM URDFs."""

from psm_model.description.instruments import Instrument, available_instruments, get_instrument
from psm_model.description.meshes import (
    JAW_HALVES,
    LINK_MESHES,
    MeshSource,
    apply_meshes,
    localize_package_uris,
    locate_meshes,
)
from psm_model.description.official import load_urdf_text_for_pinocchio, rewrite_continuous_mimics
from psm_model.description.params import (
    PARAMETER_LINKS,
    ParameterSet,
    available_parameter_sets,
    resolve_parameter_set,
)
from psm_model.description.parameter_files import load_parameter_set
from psm_model.description.render import render_urdf, urdf_path
from psm_model.description.variant import ARMS, MODELS, TOOLS, Variant, as_variant
from psm_model.description.resources import urdf_directory

__all__ = [
    "ARMS",
    "Instrument",
    "JAW_HALVES",
    "LINK_MESHES",
    "MeshSource",
    "apply_meshes",
    "as_variant",
    "localize_package_uris",
    "locate_meshes",
    "MODELS",
    "PARAMETER_LINKS",
    "TOOLS",
    "ParameterSet",
    "Variant",
    "available_instruments",
    "available_parameter_sets",
    "get_instrument",
    "load_parameter_set",
    "load_urdf_text_for_pinocchio",
    "render_urdf",
    "resolve_parameter_set",
    "rewrite_continuous_mimics",
    "urdf_directory",
    "urdf_path",
]
