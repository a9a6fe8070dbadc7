"""Process-level CPU settings for the recipes: torch threads and the C allocator.

The batched world allocates and frees the same few-megabyte temporaries every step. With
glibc's defaults, blocks that large are served by ``mmap`` and handed back to the kernel on
``free``, so every step pays page faults to get zeroed pages again: measured on the 2-core
CI machine, ``TrackingWorld.measure`` at 4096 worlds x 4 cameras took 9.2 ms per call with
the defaults and 3.5 ms with the heap kept (``recipes/benchmark.py`` reports the effect on
whole rollouts). :func:`configure_cpu` keeps freed memory in the process instead.

It changes process-wide state, so the library never calls it on import; recipes call it
once at start-up, and so can your own scripts.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

import torch

__all__ = ["configure_cpu", "keep_heap"]

# mallopt parameter ids from glibc's <malloc.h>.
_M_TRIM_THRESHOLD = -1
_M_TOP_PAD = -2
_M_MMAP_THRESHOLD = -3

_MMAP_THRESHOLD_BYTES = 1 << 30
"""Blocks below 1 GiB come from the heap (glibc caps the dynamic threshold at 32 MiB)."""
_TRIM_THRESHOLD_BYTES = 4 << 30
_TOP_PAD_BYTES = 64 << 20


def keep_heap() -> bool:
    """Makes glibc keep freed memory for reuse instead of returning it to the kernel.

    Returns:
        ``True`` when the settings were applied, ``False`` on a C library without ``mallopt``
        (musl, macOS, Windows), where nothing changes.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    ok = mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD_BYTES)
    ok &= mallopt(_M_TRIM_THRESHOLD, min(_TRIM_THRESHOLD_BYTES, 2**31 - 1))
    ok &= mallopt(_M_TOP_PAD, _TOP_PAD_BYTES)
    return bool(ok)


def configure_cpu(num_threads: int | None = None, keep_freed_memory: bool = True) -> None:
    """Start-up settings every recipe applies.

    Args:
        num_threads: torch intra-op threads (``None`` keeps torch's default). With several
            processes on few cores use 1: OpenMP spin-waiting makes oversubscription costly.
        keep_freed_memory: apply :func:`keep_heap`.
    """
    if num_threads is not None:
        if int(num_threads) < 1:
            raise ValueError(f"num_threads={num_threads} must be >= 1")
        torch.set_num_threads(int(num_threads))
    if keep_freed_memory:
        keep_heap()
