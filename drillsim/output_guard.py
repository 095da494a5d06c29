"""Who may write a run's output file, whether the file is still the run's own, and how
it is updated so that a killed process never leaves it half-written.

drillsim.output never modifies the run's file in place: each write copies the file to
an unnamed file in the same folder, appends there, and renames the copy over the
original (rewrite_atomically). A process killed at any moment, even by SIGKILL, leaves
at the output path either the file before the write or the file after it, both closed
and consistent. That opens four holes, closed here:

- Two runs on the same `-o`: the first to start holds an exclusive lock for its whole
  life, on a separate lock file next to the output (`.NAME.lock`, holding its pid, host
  and start time). A second run is refused (OutputError, exit 2) and told which run
  holds it. The lock is flock(2): the kernel drops it when the holder dies, even by
  SIGKILL, so a stale lock file never blocks a later run.
- Readers: the output itself is never locked, and the writer opens its copy with HDF5
  file locking off, so a reader (h5py.File(path) with HDF5's own locking, a viewer) can
  hold the file open while the run writes; the reader keeps the version it opened.
- A file replaced, recreated or deleted under the run: the writer remembers the
  (device, inode) of the file it last published and checks it before copying and again
  just before the rename; a foreign file raises OutputReplaced and a deleted one
  FileNotFoundError (exit 3), and neither is overwritten or created anew.
- Temporary files: the copy is made with O_TMPFILE where the system has it (Linux), so
  it has no name until the instant before the rename; elsewhere it is a hidden
  `.NAME.*.part` created with O_EXCL, removed when the write fails.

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


_FICLONE = 0x40049409  # ioctl(2): share the source's extents (btrfs, XFS): a copy in O(1)


def _copy_bytes(src: int, dst: int, size: int) -> None:
    """Copy `size` bytes of descriptor `src` to `dst` (both at offset 0): a reflink where
    the file system has one, else copy_file_range / sendfile in the kernel, else read and
    write."""
    try:
        import fcntl

        fcntl.ioctl(dst, _FICLONE, src)
        return
    except (OSError, ImportError):
        pass
    done = 0
    copy = getattr(os, "copy_file_range", None)
    while done < size:
        try:
            if copy is not None:
                n = copy(src, dst, size - done, done, done)
            else:
                n = os.sendfile(dst, src, done, size - done)
        except OSError as exc:
            if exc.errno not in (errno.EXDEV, errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
                raise
            copy = None
            n = _copy_by_hand(src, dst, done, size)
        if n == 0:
            raise OSError(errno.EIO, "the output file shrank while it was copied")
        done += n


def _copy_by_hand(src: int, dst: int, start: int, size: int) -> int:
    done = start
    while done < size:
        data = os.pread(src, min(1 << 20, size - done), done)
        if not data:
            break
        os.pwrite(dst, data, done)
        done += len(data)
    return done - start


def _own_or_raise(path: Path, identity: tuple[int, int] | None, found) -> None:
    if identity is not None and found != tuple(identity):
        raise OutputReplaced(errno.ESTALE, "the output file was replaced during the run "
                             "(another program wrote a file of that name); nothing more "
                             "was written to it, and the run's own file is gone", str(path))


def _deleted(path: Path) -> FileNotFoundError:
    """The file is gone: with its folder (removed or renamed), or alone."""
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        return FileNotFoundError(errno.ENOENT, "the output folder no longer exists",
                                 str(folder))
    return FileNotFoundError(errno.ENOENT, "the output file was deleted during the run",
                             str(path))


def rewrite_atomically(path: Path, identity: tuple[int, int] | None, edit):
    """Apply `edit(h5py_file)` to a copy of the run's file and rename the copy over it;
    returns ((device, inode) of the file now at `path`, wall seconds the copy took).

    The copy is opened by h5py through a Python file object (the descriptor of an unnamed
    O_TMPFILE file has no path HDF5 could reopen). The rename is the only step that
    changes `path`, so the file there is whole at every instant. Before the copy and
    just before the rename the file at `path` must still be the run's own (`identity`):
    OutputReplaced if it was replaced, FileNotFoundError if deleted; then nothing is
    published. Failures leave `path` as it was."""
    import h5py

    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        src = os.open(path, os.O_RDONLY | _NOFOLLOW | _CLOEXEC)
    except FileNotFoundError:
        raise _deleted(path) from None
    named: Path | None = None
    try:
        _own_or_raise(path, identity, _fd_identity(src))
        size = os.fstat(src).st_size
        try:
            fd = os.open(folder, os.O_TMPFILE | os.O_RDWR | _CLOEXEC, 0o644)
        except (AttributeError, OSError):  # no O_TMPFILE here: a hidden named copy
            named = create_exclusive(folder, f".{path.name}.", ".part")
            fd = os.open(named, os.O_RDWR | _NOFOLLOW | _CLOEXEC)
        t_copy = time.monotonic()
        try:
            _copy_bytes(src, fd, size)
            copy_seconds = time.monotonic() - t_copy
        except BaseException:
            os.close(fd)
            raise
    except BaseException:
        os.close(src)
        if named is not None:
            named.unlink(missing_ok=True)
        raise
    os.close(src)
    try:
        with os.fdopen(os.dup(fd), "r+b", buffering=0) as handle:
            with h5py.File(handle, "r+") as f:
                edit(f)
        try:
            current = identity_of(path)
        except FileNotFoundError:
            raise _deleted(path) from None
        _own_or_raise(path, identity, current)
        if named is None:  # give the unnamed copy a name, then rename it over the file
            named = _link_unnamed(fd, folder, path.name)
        os.replace(named, path)
        named = None
        return _fd_identity(fd), copy_seconds
    finally:
        os.close(fd)
        if named is not None:
            named.unlink(missing_ok=True)


def _link_unnamed(fd: int, folder: Path, name: str) -> Path:
    """A hidden name in `folder` for the O_TMPFILE file `fd` (linkat through /proc)."""
    # linkat(2) with AT_SYMLINK_FOLLOW: CPython calls it only when given a dir_fd (plain
    # link(2) would link the /proc symlink itself)
    fds = os.open("/proc/self/fd", os.O_RDONLY | os.O_DIRECTORY | _CLOEXEC)
    try:
        for _ in range(100):
            candidate = folder / f".{name}.{os.urandom(6).hex()}.part"
            try:
                os.link(str(fd), candidate, src_dir_fd=fds, follow_symlinks=True)
            except FileExistsError:
                continue
            return candidate
    finally:
        os.close(fds)
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(folder))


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
