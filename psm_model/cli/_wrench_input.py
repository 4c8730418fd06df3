"""The recording of a ``psm-wrench`` command, read through :mod:`psm_model.recordings` as
``psm-identify`` reads its logs: a ROS bag, a dVRK CSV export or a joints CSV under any naming,
with the shared recording options (``--topic``, ``--rate`` ...). A psm-model joints CSV read
without any of those options goes through :func:`psm_model.wrench.recording.read_recording`
as before. Units: seconds, rad and m, N m and N, in PSM_JOINTS order.
"""

from __future__ import annotations

from psm_model.cli._recording_options import RecordingOptions, _plain_csv, load_logs
from psm_model.wrench.recording import MINIMUM_SAMPLES, Recording, read_recording


def read_wrench_recording(path, options: RecordingOptions, minimum: int = MINIMUM_SAMPLES) -> Recording:
    """The one stretch of joint samples with efforts that the wrench commands take.

    Raises:
        InputFileError: one line naming the file: no efforts or jaw recorded, a gap (one
            stretch only: ``--start``/``--end``), too few samples, any reading error.
    """
    if options.default and _plain_csv(path):
        return read_recording(path, minimum)
    (log,) = load_logs(path, options, single="psm-wrench", minimum=minimum, needs="psm-wrench")
    return Recording.from_log(log)
