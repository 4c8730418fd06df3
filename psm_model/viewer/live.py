"""Playing a replay on a live meshcat server, in real time.

:func:`play` moves the arm's shapes frame by frame from Python: at each tick it takes the
wall-clock time since the start, maps it to trajectory time (times ``speed``, wrapping with
``loop``), interpolates the joints there, and sends the shapes' poses. The browser shows
whatever the server last received, so a page opened late joins the playback where it is.
"""

from __future__ import annotations

import logging
import time

import meshcat

from psm_model.viewer.scene import Replay, set_arm_pose
from psm_model.viewer.timeline import interpolate_joints, trajectory_time_at

logger = logging.getLogger(__name__)


def play(vis: meshcat.Visualizer, replay: Replay, trajectory_t, trajectory_q, *, loop: bool = False,
         rate: float = 30.0, clock=time.monotonic, sleep=time.sleep) -> int:
    """Move the arm along a trajectory in real time (scaled by the replay's speed).

    Args:
        vis: a visualizer on a live server, with the scene built
            (:func:`psm_model.viewer.scene.build_scene` with ``animate=False``).
        replay: the replay (its ``speed`` and geometry are used).
        trajectory_t: the trajectory's sample times [s], (N,).
        trajectory_q: its joint positions, (N, nq).
        loop: start again after the end, until interrupted (Ctrl-C).
        rate: at most this many updates per second [1/s].
        clock: seconds, monotonic (for tests: any clock).
        sleep: waits a number of seconds.

    Returns:
        The number of poses sent. Without ``loop``, the last is the trajectory's last sample.
    """
    period = 1.0 / rate
    start = clock()
    sent = 0
    while True:
        elapsed = clock() - start
        shown, finished = trajectory_time_at(elapsed, trajectory_t, replay.speed, loop)
        q = interpolate_joints(trajectory_t, trajectory_q, [shown])[0]
        set_arm_pose(vis, replay.geometry, q)
        sent += 1
        if finished:
            logger.info("playback finished after %.3f s (%d poses)", elapsed, sent)
            return sent
        next_tick = start + (int(elapsed / period) + 1) * period
        delay = next_tick - clock()
        if delay > 0:
            sleep(delay)
