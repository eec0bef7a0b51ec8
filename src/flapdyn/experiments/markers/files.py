"""DLTdv 3-D point files (Hedrick 2008, Bioinspir. Biomim. 3, 034001; github.com/tlhedrick/dltdv).

- Flat CSV, written by DLTdv7 ("flat" save) and DLTdv8 (``*xyzpts.csv``): a header line
  ``pt1_X,pt1_Y,pt1_Z,pt2_X,...`` and one line per frame, ``NaN`` where a point was not
  digitized. DLTdv8 may add other columns (``pt1filt_X``, ``pt1_X+-CI``...): only the
  ``ptN_X|Y|Z`` columns are read.
- Sparse TSV, written by DLTdv7's "sparse" save (``*xyzpts.tsv``, DLTdv8a_internal/sparseSave.m):
  a title line, ``rows<TAB>columns<TAB>nonzeros``, then ``frame<TAB>column<TAB>value`` triples
  (1-based), every absent entry a missing value (sp2full.m turns zeros into NaN).

``read_points`` returns the points as an array (frames, points, 3) in the file's length unit with
NaN gaps; ``write_points`` writes the flat CSV (what the synthetic moth produces).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flapdyn.errors import InputError

COLUMN = re.compile(r"^pt(\d+)_([XYZ])$")


@dataclass(frozen=True)
class PointFile:
    """The 3-D marker points of a DLTdv file.

    Attributes
    ----------
    points : numpy.ndarray
        (frames, n, 3) coordinates in the file's length unit (NaN: not digitized).
    numbers : tuple of int
        (n,) the DLTdv point numbers.
    layout : str
        "flat csv" or "sparse tsv".
    path : str
        The file read.
    """

    points: np.ndarray
    numbers: tuple
    layout: str
    path: str

    def point(self, number: int) -> np.ndarray:
        """(frames, 3) of DLTdv point ``number``."""
        if number not in self.numbers:
            raise InputError("roles", number, f"point {number} is not in {self.path}, which has points "
                             f"{', '.join(map(str, self.numbers))}")
        return self.points[:, self.numbers.index(number)]


def read_points(path) -> PointFile:
    """Read a DLTdv flat CSV or sparse TSV points file (module docstring).

    Parameters
    ----------
    path : path-like
        The file (DLTdv xyzpts).

    Returns
    -------
    PointFile
        The points.

    Raises
    ------
    InputError
        Naming the file if it does not exist, cannot be read, or is not a DLTdv points file.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("markers file", str(p), "does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError("markers file", str(p), f"cannot be read as text ({exc})") from None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if len(lines) < 2:
        raise InputError("markers file", str(p), "has no data lines")
    if "\t" in lines[1] and not COLUMN.match(lines[0].split(",")[0].strip()):
        return _sparse(lines, p)
    return _flat(lines, p)


def _flat(lines, p: Path) -> PointFile:
    header = [h.strip().strip('"') for h in lines[0].split(",")]
    cols = {}
    for j, name in enumerate(header):
        m = COLUMN.match(name)
        if m:
            cols[(int(m.group(1)), m.group(2))] = j
    numbers = sorted({n for n, _ in cols})
    if not numbers:
        raise InputError("markers file", str(p), "no pt1_X, pt1_Y, pt1_Z ... columns in the header (a DLTdv xyzpts "
                         f"file starts with them); found: {', '.join(header[:6])}")
    for n in numbers:
        missing = [a for a in "XYZ" if (n, a) not in cols]
        if missing:
            raise InputError("markers file", str(p), f"point {n} lacks the column(s) "
                             f"{', '.join(f'pt{n}_{a}' for a in missing)}")
    rows = []
    for k, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        if len(cells) < len(header):
            raise InputError("markers file", str(p), f"line {k} has {len(cells)} values, the header {len(header)}")
        try:
            rows.append([float(cells[cols[(n, a)]]) for n in numbers for a in "XYZ"])
        except ValueError:
            raise InputError("markers file", str(p), f"line {k} holds a value that is not a number") from None
    pts = np.array(rows).reshape(len(rows), len(numbers), 3)
    return PointFile(pts, tuple(numbers), "flat csv", str(p))


def _sparse(lines, p: Path) -> PointFile:
    try:
        frames, columns, _ = (int(float(v)) for v in lines[1].split("\t")[:3])
        entries = np.array([[float(v) for v in ln.split("\t")[:3]] for ln in lines[2:]]).reshape(-1, 3)
    except ValueError:
        raise InputError("markers file", str(p), "not a DLTdv sparse file (title, 'rows<TAB>columns<TAB>nonzeros', "
                         "then 'row<TAB>column<TAB>value' lines)") from None
    if columns % 3:
        raise InputError("markers file", str(p), f"{columns} columns: a 3-D points file has 3 per point")
    full = np.full((frames, columns), np.nan)
    i, j = entries[:, 0].astype(int) - 1, entries[:, 1].astype(int) - 1
    if len(i) and (i.min() < 0 or i.max() >= frames or j.min() < 0 or j.max() >= columns):
        raise InputError("markers file", str(p), f"an entry lies outside the declared {frames} x {columns} matrix")
    full[i, j] = entries[:, 2]
    full[full == 0] = np.nan                     # sp2full.m: zeros are missing values
    n = columns // 3
    return PointFile(full.reshape(frames, n, 3), tuple(range(1, n + 1)), "sparse tsv", str(p))


def write_points(path, points, numbers=None) -> Path:
    """Write the flat DLTdv CSV of points (NaN written as NaN, 6 decimals as DLTdv7).

    Parameters
    ----------
    path : path-like
        Output file.
    points : array_like
        (frames, n, 3) coordinates (any length unit).
    numbers : sequence of int, optional
        DLTdv point numbers; default 1..n.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    pts = np.asarray(points, dtype=float)
    numbers = list(range(1, pts.shape[1] + 1)) if numbers is None else list(numbers)
    header = ",".join(f"pt{n}_{a}" for n in numbers for a in "XYZ")
    body = "\n".join(",".join("NaN" if not np.isfinite(v) else f"{v:.6f}" for v in row)
                     for row in pts.reshape(len(pts), -1))
    out = Path(path)
    out.write_text(header + "\n" + body + "\n", encoding="utf-8")
    return out
