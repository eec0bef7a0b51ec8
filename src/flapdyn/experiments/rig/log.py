"""The rig's synchronized, crash-safe log: one CSV row per serial sample,

    host_time_s,device_time_ms,gamma_deg,theta_deg

host_time_s: time.monotonic() when the host read the sample's bytes, from the start of the
recording [s]; device_time_ms: the board's millis() (empty for the thesis format, whose stream
has no clock); gamma_deg: pendulum angle [deg]; theta_deg: body pitch of the newest camera frame
[deg] (empty without a camera, before its first frame or with a marker missing; the frame is at
most one frame period plus its tracking time older than the row).

Every row is flushed to the operating system as it is written and os.fsync'd at least every
second: killing the recorder loses at most the row being written (a partial last line), a power
cut at most the last second. The file grows row by row; it is not written atomically.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass

from flapdyn.errors import InputError
from flapdyn.experiments.rig.serial import read_chunk

HEADER = "host_time_s,device_time_ms,gamma_deg,theta_deg"
FSYNC_INTERVAL_S = 1.0


class RigLog:
    """Writer of a rig acquisition log (CSV: host_time_s, device_time_ms, gamma_deg, theta_deg).

    Parameters
    ----------
    path : path-like
        Log file.
    overwrite : bool
        Overwrite an existing file (refused otherwise).
    clock : callable
        Host clock returning seconds [s]; default ``time.monotonic``.

    Raises
    ------
    InputError
        If the file exists and ``overwrite`` is False.
    """

    def __init__(self, path, *, overwrite: bool = False, clock=time.monotonic):
        try:
            self._file = open(path, "w" if overwrite else "x", encoding="ascii", newline="")
        except FileExistsError:
            raise InputError("log", str(path), "exists; allow overwriting it or choose another name") from None
        self._clock = clock
        self._synced = -math.inf
        self.rows = 0
        self._write(HEADER)

    def write(self, host_time_s: float, gamma_deg: float, device_time_ms: int | None = None,
              theta_deg: float | None = None) -> None:
        """One row: times [s, ms] and angles [deg]; None (or NaN theta) is written empty."""
        device = "" if device_time_ms is None else str(device_time_ms)
        theta = "" if theta_deg is None or math.isnan(theta_deg) else f"{theta_deg:.4f}"
        self._write(f"{host_time_s:.6f},{device},{gamma_deg:.7f},{theta}")
        self.rows += 1

    def close(self) -> None:
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()

    def __enter__(self) -> RigLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _write(self, line: str) -> None:
        self._file.write(line + "\n")
        self._file.flush()
        if self._clock() - self._synced >= FSYNC_INTERVAL_S:
            os.fsync(self._file.fileno())
            self._synced = self._clock()


@dataclass(frozen=True)
class Recording:
    """What a recording wrote.

    Attributes
    ----------
    rows : int
        Rows written.
    rows_with_pitch : int
        Rows with a tracked pitch.
    seconds : float
        Duration [s].
    decoder : str
        The decoder's summary line.
    """
    rows: int
    rows_with_pitch: int
    seconds: float
    decoder: str


def record(port, decoder, log: RigLog, seconds: float, pitch=None, stop=None) -> Recording:
    """Record the rig: a log row per sample the decoder completes, with the newest tracked pitch.

    Parameters
    ----------
    port : serial.Serial
        The open port (:func:`~flapdyn.experiments.rig.serial.open_port`).
    decoder : ThesisDecoder or LinesDecoder
        The stream decoder.
    log : RigLog
        The log written.
    seconds : float
        Duration [s].
    pitch : PitchFeed, optional
        Camera tracker giving theta [deg]; None: no pitch column values.
    stop : threading.Event, optional
        Stops the recording early when set.

    Returns
    -------
    Recording
        What was written.
    """
    t0, now, with_pitch = time.monotonic(), 0.0, 0
    while now < seconds and not (stop is not None and stop.is_set()):
        chunk = read_chunk(port)
        now = time.monotonic() - t0
        theta = pitch.latest() if pitch is not None else None
        for sample in decoder.feed(chunk):
            log.write(now, sample.gamma_deg, sample.device_time_ms, theta)
            with_pitch += theta is not None
    return Recording(log.rows, with_pitch, now, decoder.summary())
