"""Files written atomically: into a temporary file beside the target, renamed over it once complete, so that a
reader never sees half a file and a failed write leaves the previous one."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yields <path>.tmp to write; renames it to `path` when the block ends without an exception, and removes it
    in any case."""
    target = Path(path)
    temporary = target.with_name(target.name + ".tmp")
    try:
        yield temporary
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)
