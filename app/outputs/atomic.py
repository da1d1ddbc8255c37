"""Files written whole and only inside the folder the user named.

``write_atomic`` writes to a temporary name beside the target and ``os.replace``s it, so an
interrupted write leaves the previous file (or none), never a part. ``output_path`` turns a
scenario's name into a safe stem inside ``out_dir``.
"""

from __future__ import annotations

import os
import re
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator

from app.errors import AppError, UsageError, quoted

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
MAX_STEM = 100


def safe_stem(name: str) -> str:
    """A file stem from a scenario name: letters, digits, ``. _ -`` only; no leading dot; never empty."""
    stem = _UNSAFE.sub("_", str(name)).strip("._")[:MAX_STEM]
    return stem or "run"


def output_path(out_dir: Path, stem: str, suffix: str) -> Path:
    """``out_dir / (safe_stem(stem) + suffix)``, checked to lie inside ``out_dir``."""
    out_dir = Path(out_dir)
    path = out_dir / f"{safe_stem(stem)}{suffix}"
    if path.resolve().parent != out_dir.resolve():
        raise UsageError(f"output file {quoted(str(path))} would leave the folder {quoted(str(out_dir))}")
    return path


def check_out_dir(out_dir: Path) -> Path:
    """Create ``out_dir`` if needed and check that files can be written there (before any run starts)."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UsageError(f"--out {quoted(str(out_dir))}: expected a folder, got an existing file")
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out_dir, prefix=".l1arm-check-"):
            pass
    except OSError as exc:
        raise UsageError(f"--out {quoted(str(out_dir))}: cannot write there ({exc.strerror or exc})") from None
    return out_dir


class OutputWriteError(AppError):
    """A file of an output folder that could not be written (a full disk, a folder removed meanwhile)."""

    def __init__(self, path: Path, exc: OSError):
        self.path = path
        super().__init__(f"cannot write {quoted(str(path))}: {exc.strerror or exc}; every file written before it "
                         "is whole (it was not written)")


def _umask() -> int:
    mask = os.umask(0o022)  # reading the umask sets it: put it back at once
    os.umask(mask)
    return mask


#: the mode a file gets from open(): 0o666 less the umask (mkstemp's temporary name has 0o600)
FILE_MODE = 0o666 & ~_umask()


@contextmanager
def write_atomic(path: Path) -> Iterator[BinaryIO]:
    """Open a temporary file beside ``path`` for binary writing; on success it replaces ``path`` with the
    mode the umask gives. An ``OSError`` (a full disk) is an ``OutputWriteError`` naming ``path``."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    except OSError as exc:
        raise OutputWriteError(path, exc) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
        os.chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError):
            raise OutputWriteError(path, exc) from None
        raise


def write_text_atomic(path: Path, text: str) -> Path:
    with write_atomic(path) as fh:
        fh.write(text.encode("utf-8"))
    return Path(path)
