"""One sweep at a time per output folder: a lock file holding the owner's pid."""

from __future__ import annotations

import os
from pathlib import Path

from drillsim.errors import OutputError

LOCK_NAME = ".drillsim-sweep.lock"


class Lock:
    """One sweep at a time per output folder (a file holding the owner's pid)."""

    def __init__(self, folder: Path):
        self.path = folder / LOCK_NAME
        self.held = False

    def __enter__(self) -> Lock:
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(self.path.read_text().strip() or "0")
                except (OSError, ValueError):
                    pid = 0
                if pid > 0 and pid != os.getpid() and _alive(pid):
                    raise OutputError(f"another drillsim sweep (pid {pid}) is writing to "
                                      f"{self.path.parent}; wait for it or remove "
                                      f"{self.path} if it is gone") from None
                self.path.unlink(missing_ok=True)  # stale: its owner is gone
                continue
            except OSError as exc:
                raise OutputError(f"cannot write the study output folder "
                                  f"{self.path.parent}: {exc.strerror or exc}") from None
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            self.held = True
            return self
        raise OutputError(f"cannot take the lock {self.path}")

    def __exit__(self, *exc) -> None:
        if self.held:
            self.path.unlink(missing_ok=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)  # signal 0: a probe, nothing is sent
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
