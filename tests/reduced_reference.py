"""The mimic-free reference, for the tests that import it by this name: see psm_model.validation.reduced_tree."""

from psm_model.validation.reduced_tree import ReducedReference  # noqa: F401
