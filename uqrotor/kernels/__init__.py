"""numba kernels: float64 arrays and scalars in SI units, no Python objects.

Cache consistency. numba's on-disk cache (``cache=True``) keys each function on its own source
file only: a kernel that calls a kernel of another file keeps the callee's old machine code
after that other file changes. (It bit us once: ``jfo.py``'s cached cold start carried a
Reynolds sweep that had been fixed since, and a later Reynolds solve in the same process ran
the stale code.) On import, this package therefore hashes the sources of all its modules and,
when the hash differs from the one stamped beside the cache, deletes this package's cache
files, so every kernel recompiles against the current sources (once; about a minute).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from numba import njit

_STAMP = "uqrotor-kernels.stamp"


@njit(cache=True)
def _probe():  # pragma: no cover - only its cache locator is used
    return 0


def sources_digest() -> str:
    """SHA-256 (16 hex digits) of the names and contents of this package's ``*.py`` files."""
    h = hashlib.sha256()
    for f in sorted(Path(__file__).parent.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def cache_directory() -> Path | None:
    """Where numba caches this package's kernels (in-tree ``__pycache__``, or numba's
    user-wide / ``NUMBA_CACHE_DIR`` location when the tree is read-only)."""
    try:
        return Path(_probe._cache._cache_path)
    except (AttributeError, RuntimeError):
        return None


def sync_cache(directory: Path | None = None) -> bool:
    """Delete the kernels' cache files if they were compiled from other sources; return True
    if files were deleted. Never raises on file-system errors (caching is an optimisation)."""
    directory = cache_directory() if directory is None else Path(directory)
    if directory is None:
        return False
    digest = sources_digest()
    stamp = directory / _STAMP
    try:
        if stamp.read_text().strip() == digest:
            return False
    except OSError:
        pass
    removed = False
    try:
        for f in list(directory.glob("*.nbi")) + list(directory.glob("*.nbc")):
            f.unlink()
            removed = True
        directory.mkdir(parents=True, exist_ok=True)
        stamp.write_text(digest + "\n")
    except OSError:
        pass
    return removed


sync_cache()
