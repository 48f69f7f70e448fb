"""Sizes checked before allocating: what an array of a trajectory, a sweep table, a reach map
or a stored dataset would need, against the memory available now."""
from __future__ import annotations

import os

from mbmap.engine.errors import MBMAPError

MEMORY_SHARE = 0.8               # at most this share of the available memory for one request


def available_memory() -> int:
    """Bytes of memory available to this process now (MemAvailable; the physical memory when
    that is unknown)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 1 << 34


def check_memory(nbytes: float, what: str, error=MBMAPError) -> None:
    """`error` naming `what` when an array of `nbytes` would not fit in the memory available."""
    have = available_memory()
    if nbytes > MEMORY_SHARE * have:
        raise error(f"{what} needs {size_text(nbytes)} of memory; {size_text(have)} are available")


def size_text(n: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{int(n)} bytes"
