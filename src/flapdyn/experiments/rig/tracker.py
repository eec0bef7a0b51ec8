"""Body pitch theta from two colour markers on the rig's body (seed 004 App. A.0.1, corrected),
from a camera or a video file, with OpenCV (the [rig] extra, imported inside the functions).

Each marker is the largest outer contour of the pixels inside its HSV box (OpenCV's ranges: hue
0..179, saturation and value 0..255; the thesis took the last contour found, a speck could win),
its centroid m10/m00, m01/m00 of the contour's image moments (sub-pixel; the thesis rounded to
integer pixels). Red
straddles hue 0: a hue range written high..low, e.g. (170, 10), is the two ranges 170..179 and
0..10 joined (the thesis's 160..190 cannot be given: OpenCV's hue stops at 179, and 160..179 misses
pure red at hue 0).

Sign: image y points down, so theta = atan2(y_tail - y_nose, x_nose - x_tail) [deg], measured from
the image's +x axis: positive nose up, counter-clockwise in the world with y up, for a camera that
sees the nose on the right of the image. With ``mirrored`` (the camera on the other side, nose on
the left) x is flipped so nose up stays positive.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass

from flapdyn.errors import InputError
from flapdyn.experiments.rig.serial import EXTRA


@dataclass(frozen=True)
class Colour:
    """An HSV box for a marker colour (OpenCV HSV ranges).

    Attributes
    ----------
    hue : tuple of int
        (low, high) hue 0..179; low > high wraps through 0.
    saturation : tuple of int
        (low, high) 0..255.
    value : tuple of int
        (low, high) 0..255.

    Raises
    ------
    InputError
        For a bound out of range, or low > high in saturation or value.
    """
    hue: tuple[int, int]
    saturation: tuple[int, int] = (100, 255)
    value: tuple[int, int] = (100, 255)

    def check(self, name: str) -> Colour:
        """This colour, or an InputError naming ``name``.hue/.saturation/.value."""
        for part, top in (("hue", 179), ("saturation", 255), ("value", 255)):
            low, high = getattr(self, part)
            if not all(isinstance(x, int) and 0 <= x <= top for x in (low, high)):
                raise InputError(f"{name}.{part}", (low, high), f"{part}: integers in 0..{top} (OpenCV HSV)"
                                 + ("; red wraps through 0: write it high..low, e.g. (170, 10)" if part == "hue" else ""))
            if part != "hue" and low > high:
                raise InputError(f"{name}.{part}", (low, high), f"{part}: low <= high")
        return self

    def boxes(self) -> list[tuple[tuple[int, int, int], tuple[int, int, int]]]:
        """The inRange boxes: one, or two joined for a hue range that wraps through 0."""
        (h0, h1), (s0, s1), (v0, v1) = self.hue, self.saturation, self.value
        hues = [(h0, h1)] if h0 <= h1 else [(h0, 179), (0, h1)]
        return [((a, s0, v0), (b, s1, v1)) for a, b in hues]


RED = Colour(hue=(170, 10))                                    # both sides of hue 0
GREEN = Colour(hue=(50, 80), saturation=(40, 255), value=(50, 255))   # the thesis's green


@dataclass(frozen=True)
class TrackerConfig:
    """Which colour marks the nose and the tail, the smallest marker area, and the image orientation.

    Attributes
    ----------
    nose : Colour
        Nose marker colour; default red.
    tail : Colour
        Tail marker colour; default green.
    min_area_px : float
        Smallest marker area [px^2], > 0.
    mirrored : bool
        Whether the image is mirrored (nose on the left).

    Raises
    ------
    InputError
        If ``min_area_px`` is not > 0.
    """
    nose: Colour = RED
    tail: Colour = GREEN
    min_area_px: float = 20.0
    mirrored: bool = False

    def __post_init__(self):
        self.nose.check("tracker.nose")
        self.tail.check("tracker.tail")
        if not self.min_area_px > 0:
            raise InputError("tracker.min_area_px", self.min_area_px, "must be > 0 px^2")


@dataclass(frozen=True)
class Pose:
    """Marker centroids and pitch found in one frame.

    Attributes
    ----------
    nose_px, tail_px : tuple of float or None
        Centroids (x, y) [px] (None: not found).
    theta_deg : float
        Body pitch theta [deg] (NaN if a marker is missing).
    """
    nose_px: tuple[float, float] | None
    tail_px: tuple[float, float] | None
    theta_deg: float


def cv2_module():
    """OpenCV (the ``rig`` extra), imported on first use.

    Returns
    -------
    module
        ``cv2``.

    Raises
    ------
    InputError
        With a one-line message naming the extra when OpenCV is not installed.
    """
    try:
        import cv2
    except ImportError:
        raise InputError("marker tracking", "needs the rig extra", EXTRA) from None
    return cv2


def pitch_deg(nose: tuple[float, float], tail: tuple[float, float], mirrored: bool = False) -> float:
    """Body pitch from the image positions of the nose and tail markers (image y down).

    Parameters
    ----------
    nose, tail : tuple of float
        Marker positions (x, y) [px].
    mirrored : bool
        Whether the image is mirrored (nose on the left).

    Returns
    -------
    float
        theta [deg], nose up positive.
    """
    dx = nose[0] - tail[0]
    return math.degrees(math.atan2(tail[1] - nose[1], -dx if mirrored else dx))


def centroid(hsv, colour: Colour, min_area_px: float) -> tuple[float, float] | None:
    """The centroid of the largest contour inside a colour box.

    Parameters
    ----------
    hsv : numpy.ndarray
        HSV image (OpenCV ranges).
    colour : Colour
        The marker colour.
    min_area_px : float
        Smallest contour area [px^2].

    Returns
    -------
    tuple of float or None
        (x, y) [px]; None when no contour reaches ``min_area_px``.
    """
    cv2 = cv2_module()
    mask = None
    for low, high in colour.boxes():
        part = cv2.inRange(hsv, low, high)
        mask = part if mask is None else cv2.bitwise_or(mask, part)
    contours = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)[-2]
    if not contours:
        return None
    m = cv2.moments(max(contours, key=cv2.contourArea))
    return (m["m10"] / m["m00"], m["m01"] / m["m00"]) if m["m00"] >= min_area_px else None


def track_frame(frame_bgr, config: TrackerConfig = TrackerConfig()) -> Pose:
    """The markers and theta in one BGR frame.

    Parameters
    ----------
    frame_bgr : numpy.ndarray
        OpenCV BGR image.
    config : TrackerConfig
        Marker colours and area.

    Returns
    -------
    Pose
        Centroids [px] and theta [deg].
    """
    cv2 = cv2_module()
    hsv = cv2.cvtColor(frame_bgr, cv2.COLOR_BGR2HSV)
    nose = centroid(hsv, config.nose, config.min_area_px)
    tail = centroid(hsv, config.tail, config.min_area_px)
    theta = math.nan if nose is None or tail is None else pitch_deg(nose, tail, config.mirrored)
    return Pose(nose, tail, theta)


def open_capture(camera: int | None = None, video: str | None = None):
    """cv2.VideoCapture of a camera index or of a video file.

    Parameters
    ----------
    camera : int, optional
        Camera index >= 0 (used when ``video`` is None).
    video : str, optional
        Video file path.

    Returns
    -------
    cv2.VideoCapture
        The open capture.

    Raises
    ------
    InputError
        For a negative camera index, or a source OpenCV cannot open (or without the rig extra).
    """
    cv2 = cv2_module()
    if video is None and not (isinstance(camera, int) and camera >= 0):
        raise InputError("camera", camera, "a camera number >= 0")      # OpenCV crashes on -1
    source, name = (camera, "camera") if video is None else (str(video), "video")
    quiet = cv2.utils.logging
    level = quiet.getLogLevel()
    quiet.setLogLevel(quiet.LOG_LEVEL_ERROR)          # a failure is reported below, in one line
    try:
        capture = cv2.VideoCapture(source)
    finally:
        quiet.setLogLevel(level)
    if not capture.isOpened():
        raise InputError(name, source, "cannot be opened by OpenCV" + (" (no such camera)" if video is None
                                                                      else " (missing or not a video)"))
    return capture


class PitchFeed:
    """Frames tracked in a background thread; :meth:`latest` is the newest frame's theta.

    A video file is replayed at ``pace_fps`` from entering the feed on, as if it were a live
    camera. Use as a context manager.

    Parameters
    ----------
    capture : cv2.VideoCapture
        The frame source (:func:`open_capture`).
    config : TrackerConfig
        Marker colours and area.
    pace_fps : float, optional
        Replay rate [frames/s] of a video file; None: as fast as frames come.
    """

    def __init__(self, capture, config: TrackerConfig = TrackerConfig(), pace_fps: float | None = None):
        self.capture, self.config, self.pace_fps = capture, config, pace_fps
        self.frames = 0
        self._theta = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def latest(self) -> float | None:
        """The newest frame's theta [deg], or None (before the first frame, after the source ended, or
        with a marker missing).
        """
        return self._theta

    def __enter__(self) -> PitchFeed:
        self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join()
        self.capture.release()

    def _loop(self) -> None:
        t0 = time.monotonic()
        try:
            while not self._stop.is_set():
                if self.pace_fps:
                    time.sleep(max(0.0, t0 + self.frames / self.pace_fps - time.monotonic()))
                ok, frame = self.capture.read()
                if not ok:
                    break
                theta = track_frame(frame, self.config).theta_deg
                self._theta = None if math.isnan(theta) else theta
                self.frames += 1
        finally:
            self._theta = None                  # no stale pitch once the source stops
