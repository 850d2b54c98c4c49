"""The output transaction: every file a run writes goes under a temporary name beside
its target and is published (renamed into place) only when the whole run succeeded
(`Outputs`, `replacing`), so a failed run leaves nothing half-written and never
destroys a file the user had; numbered names claimed exclusively."""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import signal
import stat
import tempfile
from pathlib import Path

from .errors import SnhcError


def check_writable(path: Path) -> None:
    """Raise SnhcError unless a file can be created at `path` (checked before any work)."""
    path = destination(path)
    if path.is_dir():
        raise SnhcError(f"{path} is a folder; give a file name for the output")
    if special(path):
        if not os.access(path, os.W_OK):
            raise SnhcError(f"cannot write {path}: it is not writable")
        return
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise SnhcError(f"cannot write {path}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise SnhcError(f"cannot write {path}: the folder {parent} is not writable")


def destination(path: Path) -> Path:
    """Where writing `path` really goes: through a symbolic link to the file it names (as a
    shell's `>` does), so that the link stays a link."""
    return Path(os.path.realpath(path)) if Path(path).is_symlink() else Path(path)


def special(path: Path) -> bool:
    """A device, FIFO or socket: written into, never renamed over."""
    return path.exists() and not path.is_file() and not path.is_dir()


def _same(a: Path, b: Path) -> bool:
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return Path(os.path.abspath(a)) == Path(os.path.abspath(b))


def _temp_beside(path: Path, suffix: str) -> Path:
    folder = None if special(path) else path.parent  # /dev is not a place for our files
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=folder)
    os.close(fd)
    return Path(name)


@contextlib.contextmanager
def claim_numbered(folder: Path, after: int, suffix: str):
    """(n, folder/NNNN{suffix}), the first free number after `after`, claimed by creating
    the file empty (O_EXCL: of two processes numbering into one folder, each gets its own)
    for the block to publish its output onto; if the block fails, the empty claim goes."""
    n = after
    while True:
        n += 1
        path = Path(folder) / f"{n:04d}{suffix}"
        try:
            os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
            break
        except FileExistsError:
            continue
    try:
        yield n, path
    except BaseException:
        if path.is_file() and path.stat().st_size == 0:
            path.unlink()
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def publish(tmp: Path, path: Path, mode: int = 0o666) -> None:
    """Give a finished temporary file or folder its final name (`path` already through its
    links: `destination`). An existing file keeps its permissions, a new one gets those a
    plainly created one would have (mkstemp makes them private); a device or FIFO is written
    into, not replaced."""
    if special(path):
        with open(tmp, "rb") as src, open(path, "wb") as out:
            shutil.copyfileobj(src, out)
        tmp.unlink()
        return
    os.chmod(tmp, stat.S_IMODE(path.stat().st_mode) if path.is_file() else mode & ~_umask())
    os.replace(tmp, path)


@contextlib.contextmanager
def replacing(path: Path, suffix: str = ""):
    """A temporary file beside `path` to write; renamed onto `path` when the block
    completes, removed if it fails (so `path` is never half-written or lost)."""
    path = destination(path)
    path = Path(path)
    tmp = _temp_beside(path, suffix or path.suffix)
    try:
        yield tmp
        publish(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes(path: Path, data: bytes) -> None:
    with replacing(path) as tmp:
        tmp.write_bytes(data)


class Outputs:
    """Every output of one run, published together: each is written under a temporary name
    beside its target (`file`, `folder`), and `commit` renames them all into place once
    every one is complete; `abort` (or leaving the `with` block by an exception) removes
    them. A failed run leaves nothing half-written and replaces no file the user had."""

    def __init__(self, keep=()) -> None:
        self._pending: list[tuple[Path, Path, int]] = []  # (temporary, target, mode)
        self._keep = [Path(p) for p in keep if p is not None]  # the run's inputs

    def _claim(self, target: Path) -> Path:
        target = destination(target)
        if any(_same(target, p) for p in self._keep):
            raise SnhcError(f"the output {target} is one of this run's inputs; name another "
                            "file")
        if any(_same(target, t) for _, t, _ in self._pending):
            raise SnhcError(f"two outputs are the same file {target}; give each its own name")
        return target

    def file(self, target: Path, suffix: str = "") -> Path:
        target = self._claim(Path(target))
        tmp = _temp_beside(target, suffix or target.suffix)
        self._pending.append((tmp, target, 0o666))
        return tmp

    def folder(self, target: Path) -> Path:
        target = self._claim(Path(target))
        if target.exists() and (not target.is_dir() or any(target.iterdir())):
            raise SnhcError(f"the frames folder {target} already exists and is not empty; "
                            "remove it or name a new one")
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
        self._pending.append((tmp, target, 0o777))
        return tmp

    def commit(self) -> None:
        """Rename every output into place, holding a lock on each of their folders, so that
        of two runs writing the same outputs at once one run's set wins whole; Ctrl+C and
        termination wait until all are renamed."""
        with contextlib.ExitStack() as locks:
            before = signal.pthread_sigmask(signal.SIG_BLOCK,
                                            {signal.SIGINT, signal.SIGTERM, signal.SIGHUP})
            locks.callback(signal.pthread_sigmask, signal.SIG_SETMASK, before)
            for folder in sorted({t.parent.resolve() for _, t, _ in self._pending}):
                fd = os.open(folder, os.O_RDONLY)
                locks.callback(os.close, fd)
                fcntl.flock(fd, fcntl.LOCK_EX)
            for tmp, target, mode in self._pending:
                if tmp.is_dir() and target.is_dir():
                    target.rmdir()  # empty, checked in folder()
                publish(tmp, target, mode)
        self._pending.clear()

    def abort(self) -> None:
        for tmp, _, _ in self._pending:
            if tmp.is_dir():
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                tmp.unlink(missing_ok=True)
        self._pending.clear()

    def __enter__(self) -> Outputs:
        return self

    def __exit__(self, kind, *_) -> None:
        self.abort()  # after commit() there is nothing left to remove
