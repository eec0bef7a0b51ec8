"""numerics.allocator: fixed glibc malloc thresholds keep NumPy's freed pages for the next call."""

import ctypes
import resource
import sys

import numpy as np
import pytest

from flapdyn.numerics.allocator import (MMAP_THRESHOLD, THRESHOLDS, TRIM_THRESHOLD, freed_memory_kept,
                                       keep_freed_memory)

glibc = pytest.mark.skipif(not sys.platform.startswith("linux") or not hasattr(ctypes.CDLL(None), "mallopt"),
                           reason="glibc's mallopt is Linux-only")


def _faults_taking_and_freeing(nbytes: int, times: int) -> int:
    """Minor page faults while an array of nbytes is taken, written and freed ``times`` times."""
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(times):
        a = np.empty(nbytes // 8)
        a[:] = 1.0
        del a
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before


@glibc
def test_fixed_thresholds_stop_the_page_faults_of_a_small_trim_threshold():
    """dask's nanny setting (trim above 64 KiB, which fixes the mmap threshold at 128 KiB) maps a
    2 MiB array afresh each time: 512 faults per take. With keep_freed_memory the pages stay."""
    mallopt = ctypes.CDLL(None).mallopt
    assert mallopt(-1, 65536) == 1                   # M_TRIM_THRESHOLD as dask's nanny sets it
    pages = 2 * 2**20 // resource.getpagesize()
    assert _faults_taking_and_freeing(2 * 2**20, 20) >= 10 * pages      # the measurement sees them
    assert keep_freed_memory() and freed_memory_kept()
    _faults_taking_and_freeing(2 * 2**20, 1)         # first take: the heap grows once
    assert _faults_taking_and_freeing(2 * 2**20, 20) < pages


def test_worker_environment_is_what_the_docs_give_remote_clusters():
    """docs/sweeps.md (remote clusters) tells users to set these two values."""
    assert TRIM_THRESHOLD == 2 * MMAP_THRESHOLD == 64 * 2**20
    assert THRESHOLDS == {"MALLOC_MMAP_THRESHOLD_": "33554432", "MALLOC_TRIM_THRESHOLD_": "67108864"}


def test_the_environment_counts_as_kept(monkeypatch):
    """Workers started with THRESHOLDS in their environment (the sweep's local cluster)."""
    import flapdyn.numerics.allocator as allocator

    monkeypatch.setattr(allocator, "_kept", False)
    for name in THRESHOLDS:
        monkeypatch.delenv(name, raising=False)
    assert not freed_memory_kept()
    for name, value in THRESHOLDS.items():
        monkeypatch.setenv(name, value)
    assert freed_memory_kept()
