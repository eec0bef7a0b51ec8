"""How much freed memory the C allocator keeps: glibc malloc's thresholds for this process.

NumPy takes every array's memory from malloc. glibc maps a block above M_MMAP_THRESHOLD afresh
each time and gives the top of the heap back to the system once more than M_TRIM_THRESHOLD of it
is free; both start small and adapt (threshold = the largest mapped block freed so far, trim
twice that). A batched load evaluation frees and takes again a few MiB of temporaries per call,
and the adaptive values trim them away on every call: the next call faults every page in again
(93 page faults per averaged study point in blocks of 16 flyers, which then took 452 us against
366 us, measured on the 2-core machine, docs/benchmarks.md). Fixed thresholds at the adaptive
maximum (32 MiB, trim twice that) keep the pages; the batched evaluations use their large blocks
only where they are set (freed_memory_kept). dask's nanny sets MALLOC_TRIM_THRESHOLD_ = 64 KiB
for its workers, which is worse still; the sweep runner starts its workers with THRESHOLDS as
environment variables instead."""

from __future__ import annotations

import ctypes
import os
import sys

MMAP_THRESHOLD = 32 * 2**20      # [bytes] glibc's DEFAULT_MMAP_THRESHOLD_MAX on 64-bit systems
TRIM_THRESHOLD = 2 * MMAP_THRESHOLD
THRESHOLDS = {"MALLOC_MMAP_THRESHOLD_": str(MMAP_THRESHOLD), "MALLOC_TRIM_THRESHOLD_": str(TRIM_THRESHOLD)}
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3       # mallopt parameters (malloc.h)
_kept = False


def keep_freed_memory() -> bool:
    """Set this process's malloc thresholds to THRESHOLDS (glibc only; the CLI does it on start).

    Returns
    -------
    bool
        Whether both were set (False on other C libraries and systems, where nothing changes).
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    global _kept
    _kept = mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1 and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1
    return _kept


def freed_memory_kept() -> bool:
    """Whether this process runs with fixed malloc thresholds: :func:`keep_freed_memory` set them,
    or the environment did at start (THRESHOLDS, as the sweep's local workers get them). The
    batched load evaluations use large blocks only then; with glibc's adaptive thresholds a block
    of 16 flyers faults its pages in again on every call and runs slower than one flyer at a time
    (1.3 times at 48 nodes, 2.2 times at 144)."""
    return _kept or all(os.environ.get(name) == value for name, value in THRESHOLDS.items())
