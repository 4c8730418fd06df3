"""The user's own dVRK recordings, read into one joint log for every command.

Containers: ROS 1 ``.bag`` and ROS 2 bags (folders, ``.db3``, ``.mcap``; the optional extra
``bags``), the dVRK's CSV exports, and psm-model's CSV under any joint naming. One module per
concern:

- :mod:`~psm_model.recordings.reader`: which container, and reading it;
- :mod:`~psm_model.recordings.bags`, :mod:`~psm_model.recordings.dvrk_csv`,
  :mod:`~psm_model.recordings.own_csv`: the containers;
- :mod:`~psm_model.recordings.names`: joint and topic names; :mod:`~psm_model.recordings.topics`:
  choosing and merging topics;
- :mod:`~psm_model.recordings.joint_log`: the uniform joint-log type
  :class:`~psm_model.recordings.joint_log.RecordedJoints`;
- :mod:`~psm_model.recordings.bounds`: the physical bound every reader holds a log to;
  :mod:`~psm_model.recordings.bag_bounds`: a bag's own lengths and counts against its size;
- :mod:`~psm_model.recordings.timebase`: time units; :mod:`~psm_model.recordings.resample`:
  the uniform grid, jitter, drops and gaps; :mod:`~psm_model.recordings.units`: degrees and
  millimetres;
- the commands' shared options live in :mod:`psm_model.cli._recording_options`;
  :mod:`~psm_model.recordings.info`: ``psm-log --info``.

Units: seconds, radians, metres, N m and N, in the dVRK's joint space and
:data:`psm_model.constants.PSM_JOINTS` order.
"""

from __future__ import annotations

from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.reader import ReadOptions, container, read_recording
from psm_model.recordings.resample import Timing, resample, timing

__all__ = ["RecordedJoints", "ReadOptions", "Timing", "container", "read_recording", "resample", "timing"]
