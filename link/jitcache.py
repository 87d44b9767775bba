"""Numba's on-disk cache, kept honest across source changes.

``@njit(cache=True)`` re-uses a cached machine-code file while the *decorated function's own*
source file is unchanged (numba stamps the index with that file's modification time and
size only). A kernel that calls numba functions from other modules therefore keeps running
the old callees after those modules change (a ``git pull``, a local edit): results from
code that is no longer there, silently. Measured here once: a derivative cache compiled
before a rotor commit ran the old rotor for the rest of the day.

:func:`invalidate_stale` closes that gap for one package: it hashes the package's ``*.py``
sources (docs/performance.md) and, when the hash differs from the one recorded beside the cache,
deletes the package's ``*.nbi`` / ``*.nbc`` files before any kernel is loaded, then records
the new hash. ``plant_sim``, ``fcs`` and ``tools`` (whose benchmark kernels call the
plant's) call it from their ``__init__``. Only numba's default
location (``__pycache__`` beside the sources) is handled; with ``NUMBA_CACHE_DIR`` set, or
when the package directory is read-only, this does nothing and the cache is the user's.
Two processes starting at once may both clear and both recompile: slower, never wrong.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

STAMP_NAME = "aar-numba-sources.sha256"


def sources_digest(*dirs: Path) -> str:
    """SHA-256 over the paths and contents of every ``*.py`` under ``dirs``."""
    h = hashlib.sha256()
    for d in dirs:
        for p in sorted(d.rglob("*.py")):
            h.update(f"{d.name}/{p.relative_to(d)}".encode())
            h.update(b"\0")
            h.update(p.read_bytes())
            h.update(b"\0")
    return h.hexdigest()


def invalidate_stale(package_dir: str | Path, *depends_on: str | Path) -> bool:
    """Delete the package's numba cache files if its sources (or those of the packages its
    kernels call into, ``depends_on``) changed since they were written (module doc); True
    if it deleted any. Never raises for file-system trouble."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    root = Path(package_dir)
    stamp = root / "__pycache__" / STAMP_NAME
    try:
        digest = sources_digest(root, *(Path(d) for d in depends_on))
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        removed = False
        for pattern in ("*.nbi", "*.nbc"):
            for f in root.rglob(pattern):
                if f.parent.name == "__pycache__":
                    f.unlink(missing_ok=True)
                    removed = True
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{STAMP_NAME}.{os.getpid()}.tmp")
        tmp.write_text(digest + "\n")
        os.replace(tmp, stamp)
        return removed
    except OSError:
        return False
