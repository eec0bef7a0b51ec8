"""The pendulum angle gamma from the rig's Arduino (seed 004, Hall angle sensor on A0, 10-bit
analogRead: 360/1024 = 0.3515625 deg per count), in two stream formats.

``thesis``: the thesis sketch (seed 004 App. A.0.4) prints, every 60 ms at 115200 baud and with
no separator, ``round((count * 360 / 1024 - offset + 180) * 1e4)`` (offset = its ThetaOffset,
185 deg), so gamma = value / 1e4 - 180 deg. Decoded by fixed width (7 digits: gamma >= -80 deg;
below that the value is shorter and the stream cannot be split), each window checked for
plausibility (7 digits, a count in 0..1023, within 1 of the count's printed value: the sketch
rounds in float32). Out of lock (at the start: the partial first chunk after the DTR reset on
connect; after a window fails: dropped bytes, a reset mid-sample, line noise) the decoder locks
on the one byte phase whose next windows are plausible (at least LOCK of them, the longest run);
while two phases fit equally (a motionless pendulum whose rotated digits also lie on the grid,
e.g. 1261328 and 1328126) it waits rather than guess.

``lines``: firmware/flapdyn_rig/flapdyn_rig.ino prints ``t_ms,count*SS`` lines (SS: the byte sum
of ``t_ms,count`` mod 256 in two hex digits, so a dropped byte fails the line) every 5 ms, and
``#flapdyn_rig ...`` after each reset (with a newline first, which ends a line the reset cut).
The first line after connecting is dropped (it may be partial); gamma = count * 360/1024 - offset.
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass

from flapdyn.errors import InputError

BAUD = 115200
COUNTS = 1024                     # 10-bit analogRead
DEG_PER_COUNT = 360.0 / COUNTS    # 0.3515625 deg
THESIS_OFFSET_DEG = 185.0         # ThetaOffset of the thesis sketch
WIDTH = 7                         # digits of a thesis sample
LOCK = 2                          # plausible windows in a row needed to lock on a phase
MAX_WAIT_BYTES = 64 * WIDTH       # an ambiguous phase is held this long before its oldest sample is dropped
LINE = re.compile(rb"(\d{1,10}),(\d{1,4})\*([0-9A-F]{2})")
EXTRA = "install it: pip install 'flapdyn[rig]' (pyserial, opencv-python-headless)"


@dataclass(frozen=True)
class Sample:
    """One reading of the rig's angle encoder.

    Attributes
    ----------
    count : int
        ADC count (0..1023).
    gamma_deg : float
        Pendulum angle gamma [deg].
    device_time_ms : int or None
        Device clock [ms] (None: thesis format, which has none).
    """
    count: int
    gamma_deg: float
    device_time_ms: int | None = None


def count_angle(count: int, offset_deg: float) -> float:
    """gamma of an ADC count: count * 360/1024 - offset.

    Parameters
    ----------
    count : int
        ADC count.
    offset_deg : float
        Offset [deg] (the thesis sketch's ThetaOffset).

    Returns
    -------
    float
        gamma [deg].

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.2 (data acquisition).
    """
    return count * DEG_PER_COUNT - offset_deg


class ThesisDecoder:
    """Fixed-width decoder of the thesis sketch's serial stream.

    ``feed(bytes)`` returns the samples completed; ``discarded_bytes`` counts what could not be
    decoded.

    Parameters
    ----------
    offset_deg : float
        Angle offset [deg] (:func:`count_angle`).

    References
    ----------
    .. [1] Kiani, M. (2018). Experimental demonstration of the vibrational stability phenomenon in
       bio-inspired flight. M.S. thesis, University of California, Irvine.
       Sec. 4.2.
    """

    def __init__(self, offset_deg: float = THESIS_OFFSET_DEG):
        self.offset_deg = offset_deg
        self.discarded_bytes = 0
        self._buf = bytearray()
        self._locked = False

    def feed(self, data: bytes) -> list[Sample]:
        self._buf += data
        out = []
        while self._locked or self._hunt():
            while len(self._buf) >= WIDTH and (count := self._count(0)) is not None:
                out.append(Sample(count, count_angle(count, self.offset_deg)))
                del self._buf[:WIDTH]
            if len(self._buf) < WIDTH:
                return out
            self._locked = False
        return out

    def summary(self) -> str:
        return f"{self.discarded_bytes} bytes discarded (partial or dropped)"

    def _count(self, start: int) -> int | None:
        """The ADC count of the 7-byte window at ``start``, or None if it is not plausible."""
        window = bytes(self._buf[start:start + WIDTH])
        if len(window) < WIDTH or not window.isdigit() or window[0] == ord("0"):
            return None
        value = int(window)
        count = round((value / 1e4 - 180.0 + self.offset_deg) / DEG_PER_COUNT)
        printed = (count_angle(count, self.offset_deg) + 180.0) * 1e4
        return count if 0 <= count < COUNTS and abs(value - printed) <= 1.0 else None

    def _run(self, start: int, most: int) -> int:
        """Plausible windows in a row from ``start``, counted up to ``most``."""
        n = 0
        while n < most and self._count(start + n * WIDTH) is not None:
            n += 1
        return n

    def _drop(self, n: int) -> None:
        del self._buf[:n]
        self.discarded_bytes += n

    def _hunt(self) -> bool:
        """Lock on the one phase with the longest run of plausible windows (at least LOCK), each
        phase judged over the windows complete at every phase; drop bytes while none qualifies;
        False: wait for more bytes (too few, or phases tied through all of them)."""
        while len(self._buf) >= (LOCK + 1) * WIDTH - 1:
            span = (len(self._buf) - WIDTH + 1) // WIDTH
            runs = [self._run(phase, span) for phase in range(WIDTH)]
            best = max(runs)
            if best >= LOCK and runs.count(best) == 1:
                self._drop(runs.index(best))
                self._locked = True
                return True
            if best < span or best < LOCK:
                self._drop(1)
            elif len(self._buf) > MAX_WAIT_BYTES:
                self._drop(WIDTH)
            else:
                return False
        return False


class LinesDecoder:
    """Decoder of the flapdyn_rig firmware's lines.

    ``feed(bytes)`` returns the samples completed; ``rejected_lines`` counts lines that failed
    (partial, checksum, range), ``resets`` the boot banners seen.

    Parameters
    ----------
    offset_deg : float
        Angle offset [deg] (:func:`count_angle`).
    """

    def __init__(self, offset_deg: float = THESIS_OFFSET_DEG):
        self.offset_deg = offset_deg
        self.rejected_lines = 0
        self.resets = 0
        self._buf = bytearray()
        self._first = True

    def feed(self, data: bytes) -> list[Sample]:
        self._buf += data
        *lines, rest = self._buf.split(b"\n")
        self._buf = bytearray(rest)
        if lines and self._first:          # what came before the first newline may be partial
            lines, self._first = lines[1:], False
        return [s for s in map(self._sample, lines) if s is not None]

    def summary(self) -> str:
        return f"{self.rejected_lines} lines rejected, {self.resets} board resets"

    def _sample(self, line: bytes) -> Sample | None:
        line = line.rstrip(b"\r")
        if line.startswith(b"#"):
            self.resets += line.startswith(b"#flapdyn_rig")
            return None
        match = LINE.fullmatch(line)
        if (match is None or int(match[3], 16) != sum(line[:match.start(3) - 1]) % 256
                or int(match[2]) >= COUNTS):
            self.rejected_lines += bool(line)
            return None
        count = int(match[2])
        return Sample(count, count_angle(count, self.offset_deg), int(match[1]))


def decoder(fmt: str, offset_deg: float = THESIS_OFFSET_DEG):
    """The decoder of a stream format.

    Parameters
    ----------
    fmt : {"thesis", "lines"}
        The thesis sketch's stream, or the flapdyn_rig firmware's lines.
    offset_deg : float
        Angle offset [deg].

    Returns
    -------
    ThesisDecoder or LinesDecoder
        The decoder.

    Raises
    ------
    InputError
        For an unknown format.
    """
    kinds = {"thesis": ThesisDecoder, "lines": LinesDecoder}
    if fmt not in kinds:
        raise InputError("format", fmt, "allowed: thesis (the thesis sketch) or lines (firmware/flapdyn_rig)")
    return kinds[fmt](offset_deg)


def open_port(port: str, baud: int = BAUD, timeout_s: float = 0.02):
    """Open the serial port (pyserial, exclusive; opening asserts DTR, which resets an Uno).

    Parameters
    ----------
    port : str
        Device path (e.g. /dev/ttyACM0).
    baud : int
        Baud rate [bit/s].
    timeout_s : float
        Read timeout [s].

    Returns
    -------
    serial.Serial
        The open port.

    Raises
    ------
    InputError
        Without the ``rig`` extra (pyserial), for a path that is not a character device, or one
        that cannot be opened.
    """
    try:
        import serial
    except ImportError:
        raise InputError("serial port", "needs the rig extra", EXTRA) from None
    if os.name == "posix" and os.path.exists(port) and not stat.S_ISCHR(os.stat(port).st_mode):
        raise InputError("port", port, "is not a serial device (a character device such as /dev/ttyACM0)")
    try:
        return serial.Serial(port, baud, timeout=timeout_s, exclusive=True)
    except (serial.SerialException, ValueError) as exc:
        why = ("another program holds it" if "exclusively lock" in str(exc)
               else os.strerror(exc.errno) if getattr(exc, "errno", None) else str(exc))
        raise InputError("port", port, f"cannot be opened ({why})") from None


def read_chunk(port) -> bytes:
    """The bytes waiting on a port (at least one, or none after its timeout).

    Parameters
    ----------
    port : serial.Serial
        An open port.

    Returns
    -------
    bytes
        What was read.
    """
    return port.read(port.in_waiting or 1)
