"""The modified-DH reference, for the tests that import it by this name: see psm_model.validation.dh_table."""

from psm_model.validation.dh_table import (  # noqa: F401
    DH_LINKS,
    DH_ROWS,
    TIP_HOME_POSITION,
    TIP_HOME_ROTATION,
    TIP_ROW,
    TOOL_SHAFT,
    dh_frames,
    dh_tip,
    modified_dh,
)
