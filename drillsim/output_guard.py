"""Who may write a run's output file, and whether the file is still the run's own.

drillsim.output appends each chunk by reopening the file by name (so a killed process
leaves a closed, consistent file). That opens three holes, closed here:

- Two runs on the same `-o`: the first to start holds an exclusive lock for its whole
  life, on a separate lock file next to the output (`.NAME.lock`, holding its pid, host
  and start time). A second run is refused (OutputError, exit 2) and told which run
  holds it. The lock is flock(2): the kernel drops it when the holder dies, even by
  SIGKILL, so a stale lock file never blocks a later run.
- Readers: the output itself is never locked, and the writer opens it with HDF5 file
  locking off, so a reader (h5py.File(path) with HDF5's own locking, a viewer) can hold
  the file open while the run writes; it cannot break the writer's lock, which is not
  on the file it opens.
- A file replaced or recreated under the run: the writer remembers the (device, inode)
  of the file it created and checks the file HDF5 actually opened (its descriptor) at
  every append; a foreign file raises OutputReplaced (exit 3) before anything is
  written to it.

Paths: `--overwrite` replaces only a regular file (never a device, a FIFO or a folder),
and the helper files are created with O_EXCL | O_NOFOLLOW, so a planted symlink cannot
redirect a write.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import stat
import time
from pathlib import Path

from drillsim.errors import OutputError

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)


class OutputReplaced(OSError):
    """The file at the output path is no longer the one this run created."""


# --------------------------------------------------------------------------- paths
def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link")):
        if test(mode):
            return name
    return "not a regular file"


def check_replaceable(path: Path) -> None:
    """OutputError unless `path` is absent or a regular file (what --overwrite may
    replace). A symbolic link is refused too: replacing it would not write where it
    points, and following it could replace a device."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(mode):
        raise OutputError(f"{path} is {_kind(mode)}, not a regular file; --overwrite replaces "
                          "only regular files: choose another output name")


def create_exclusive(folder: Path, prefix: str, suffix: str) -> Path:
    """A new empty file in `folder`, named prefix + random + suffix, created with
    O_CREAT | O_EXCL | O_NOFOLLOW (never an existing file, never through a symlink)."""
    for _ in range(100):
        name = f"{prefix}{os.urandom(6).hex()}{suffix}"
        candidate = folder / name
        try:
            fd = os.open(candidate, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC,
                         0o644)
        except FileExistsError:
            continue
        os.close(fd)
        return candidate
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(folder))


def probe_writable(folder: Path, name: str) -> None:
    """OSError unless a file can be created in `folder` (a probe, removed at once)."""
    probe = create_exclusive(folder, f".{name}.", ".probe")
    probe.unlink()


# --------------------------------------------------------------------------- identity
def identity_of(path: Path) -> tuple[int, int]:
    """(device, inode) of the file at `path` (a rename keeps both)."""
    st = os.stat(path)
    return st.st_dev, st.st_ino


def open_own(path: Path, identity: tuple[int, int] | None, mode: str = "r+"):
    """h5py.File(path, mode) without HDF5 file locking (readers may hold it open), after
    checking that the file opened is the run's own (`identity`); OutputReplaced, with
    nothing written, when it is not."""
    import h5py

    f = h5py.File(path, mode, locking=False)
    if identity is None:
        return f
    try:
        st = os.fstat(f.id.get_vfd_handle())
        found = (st.st_dev, st.st_ino)
    except Exception:  # noqa: BLE001 - a driver without a descriptor: check by name
        found = identity_of(path)
    if found != tuple(identity):
        f.close()
        raise OutputReplaced(errno.ESTALE, "the output file was replaced during the run "
                             "(another program wrote a file of that name); nothing more "
                             "was written to it, and the run's own file is gone", str(path))
    return f


# --------------------------------------------------------------------------- the lock
def lock_path(output: Path) -> Path:
    return output.with_name(f".{output.name}.lock")


class WriterLock:
    """An exclusive flock(2) on `.NAME.lock` next to the output, held for a whole run."""

    def __init__(self, output: Path):
        self.output = Path(output)
        self.path = lock_path(self.output)
        self._fd: int | None = None

    def acquire(self) -> "WriterLock":
        import fcntl

        folder = self.path.parent if str(self.path.parent) else Path(".")
        if not folder.is_dir():
            return self  # check_writable reports the missing folder
        for _ in range(20):
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | _NOFOLLOW | _CLOEXEC, 0o644)
            except OSError as exc:
                if exc.errno == errno.ELOOP:
                    raise OutputError(f"{self.path} is a symbolic link; remove it (drillsim "
                                      "keeps its writer lock there)") from None
                return self  # a read-only folder: check_writable says so
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _read_holder(fd)
                os.close(fd)
                raise OutputError(
                    f"{self.output} is being written by another drillsim run ({holder}); "
                    "wait for it to end, or choose another output name") from None
            except OSError:  # a file system without flock: no lock, as before
                os.close(fd)
                return self
            # a holder that just finished may have unlinked the file we opened: retry
            try:
                same = identity_of(self.path) == _fd_identity(fd)
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                os.close(fd)
                raise OutputError(f"{self.path} is not a regular file; remove it")
            info = {"pid": os.getpid(), "host": socket.gethostname(),
                    "started": time.strftime("%Y-%m-%d %H:%M:%S %Z")}
            os.ftruncate(fd, 0)
            os.write(fd, json.dumps(info).encode())
            self._fd = fd
            return self
        raise OutputError(f"cannot take the writer lock {self.path}")

    def release(self) -> None:
        if self._fd is None:
            return
        try:
            if identity_of(self.path) == _fd_identity(self._fd):
                self.path.unlink()  # still locked: no other run holds this file
        except OSError:
            pass
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> "WriterLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _fd_identity(fd: int) -> tuple[int, int]:
    st = os.fstat(fd)
    return st.st_dev, st.st_ino


def _read_holder(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode() or "{}")
        return (f"pid {info.get('pid', '?')} on {info.get('host', '?')}, "
                f"started {info.get('started', '?')}")
    except (OSError, ValueError):
        return "its pid is unknown"


# --------------------------------------------------------------------------- figures
def figure_target(output: Path, overwrite: bool) -> Path:
    """The file a figure will really be written to, checked before any work: a name
    without an extension gets '.png' (as matplotlib would add it, so the message names
    the file written); an extension matplotlib cannot write, a missing folder, a file
    that exists (unless `overwrite`) or one that is not a regular file is an
    OutputError (exit 2)."""
    from matplotlib.backend_bases import FigureCanvasBase

    output = Path(output)
    if not output.suffix:
        output = output.with_name(output.name + ".png")
    supported = FigureCanvasBase.get_supported_filetypes()
    if output.suffix[1:].lower() not in supported:
        raise OutputError(f"{output}: matplotlib cannot write '{output.suffix}' figures; use "
                          "one of " + ", ".join("." + k for k in sorted(supported)))
    folder = output.parent if str(output.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"{output}: folder {folder} does not exist")
    if os.path.lexists(output):
        check_replaceable(output)
        if not overwrite:
            raise OutputError(f"{output} exists; use --overwrite to replace it")
    return output
