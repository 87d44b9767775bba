"""Atomic result files: never a half file, never a write through a planted link.

:func:`atomic_write_bytes` writes into a temporary file created with ``O_CREAT | O_EXCL``
(``tempfile.mkstemp``: a fresh random name, mode 0600, refused if anything already has that
name, so a symlink planted beside the target is never followed) in the target's own
directory, flushes and fsyncs it, gives it the usual permissions (0666 less the umask) and
renames it over the target (``os.replace``: atomic on one file system). Used for campaign
results and the plant's and FCS's ``--stats`` files.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from pathlib import Path
from typing import Any

_UMASK = os.umask(0)
os.umask(_UMASK)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` via an O_EXCL temporary in its directory and a rename."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file normal permissions
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    """:func:`atomic_write_bytes` of ``text`` in UTF-8."""
    atomic_write_bytes(path, text.encode())


def json_safe(x: Any) -> Any:
    """``x`` with every non-finite float replaced by None (dicts, lists and tuples walked):
    what a statistics file holds, so ``json.dumps(allow_nan=False)`` always succeeds."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [json_safe(v) for v in x]
    return x
