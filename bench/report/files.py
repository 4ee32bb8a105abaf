"""Atomic file writes: a crash mid-run leaves the previous complete file, never half of one."""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from pathlib import Path

#: the CAN log's suffix (candump text)
LOG_SUFFIX = ".log"
#: characters of a file stem's readable part; the hash after it keeps stems unique
STEM_CHARS = 60


def file_stem(name: str) -> str:
    """A safe, bounded, unique file stem for a scenario id, inside any directory.

    ``patient_sweep[patient=male_p95-speed=0.5]`` -> ``patient_sweep_patient=male_p95-speed=0_5-
    733674e5``: letters, digits, ``_ = -`` only (no dot, so no suffix is ever cut off, no
    ``..``), at most :data:`STEM_CHARS` of them, then 8 hex digits of the id's SHA-256.
    """
    base = re.sub(r"[^A-Za-z0-9_=-]+", "_", name).strip("_=-")[:STEM_CHARS].rstrip("_=-")
    digest = hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()[:8]
    return f"{base or 'scenario'}-{digest}"


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: the process's umask, read once (reading it means setting it)
_UMASK = _read_umask()


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to a temporary file in the same directory, then ``os.replace`` it."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; a report is for everyone
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def atomic_write_text(path: str | Path, text: str) -> Path:
    return atomic_write_bytes(path, text.encode("utf-8"))
