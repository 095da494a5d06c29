"""The unit strings read before, kept on disk, so that a command whose plan holds only
strings it has seen needs no pint.

Why: importing pint and building its registry takes about 0.2 s, an eighth of a cached
one-second `drillsim run` (issue 16's start-up target). `drillsim.units.to_plan_unit`
is a pure function of (text, kind), so its result for a string can be kept: the value
pint gave, stored as Python's shortest repr of the float, which reads back to the same
float, so a plan read through the memo gives the same numbers to the last bit.

What is kept: only values pint read without a note (a UnitNotice, such as a mass given
for a force, is shown each time, so those strings always go through pint) and never an
error. The file is keyed by a fingerprint of `drillsim/units.py` (its spellings and
rules) and of the installed pint (path, size and time of its `__init__.py`; any upgrade
rewrites it): another version of either reads a file of its own (two installed versions
used in turn keep one each), and a file not written for STALE_DAYS is removed when
another is written.

Where: `$XDG_CACHE_HOME/drillsim/units/` (default `~/.cache`), beside the kernels'
cache. New strings are written once, when the process exits (atexit), merged with what
another process wrote meanwhile, atomically (a write to a temporary name, then a
rename). A folder that cannot be made or written, or a damaged file, only means pint is
asked again; nothing fails because of the memo.
"""

from __future__ import annotations

import atexit
import hashlib
import importlib.util
import json
import math
import os
import tempfile
import time
from pathlib import Path

# more strings than a user's plans hold; past it the file starts afresh
MAX_ENTRIES = 4096
# a memo file of another fingerprint not written for this long is removed
STALE_DAYS = 30
# the rules and spellings a value depends on, besides pint's definitions
UNITS_SOURCE = Path(__file__).with_name("units.py")


def _fingerprint() -> str:
    """16 hex digits of units.py's source and the installed pint's identity."""
    digest = hashlib.sha256(UNITS_SOURCE.read_bytes())
    spec = importlib.util.find_spec("pint")
    if spec is not None and spec.origin:
        stat = os.stat(spec.origin)
        digest.update(f"{spec.origin}|{stat.st_size}|{stat.st_mtime_ns}".encode())
    return digest.hexdigest()[:16]


def default_folder() -> Path:
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return base / "drillsim" / "units"


class UnitMemo:
    """(kind, text) -> value in the plan unit, from the file and this process."""

    def __init__(self, folder: Path | None = None, fingerprint: str | None = None):
        self.folder = Path(folder) if folder is not None else default_folder()
        self.fingerprint = fingerprint or _fingerprint()
        self.path = self.folder / f"{self.fingerprint}.json"
        self._values: dict[str, float] | None = None  # read on first use
        self._new: dict[str, float] = {}
        self._saved_at_exit = False  # save() registered with atexit

    @staticmethod
    def _key(kind: str, text: str) -> str:
        return f"{kind}\x1f{text}"

    def _read(self) -> dict[str, float]:
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}
        if not isinstance(data, dict):
            return {}
        return {key: value for key, value in data.items()
                if isinstance(key, str) and isinstance(value, float) and math.isfinite(value)}

    def get(self, kind: str, text: str) -> float | None:
        if self._values is None:
            self._values = self._read()
        return self._values.get(self._key(kind, text))

    def put(self, kind: str, text: str, value: float) -> None:
        if not math.isfinite(value):
            return
        if self._values is None:
            self._values = self._read()
        key = self._key(kind, text)
        self._values[key] = value
        if not self._saved_at_exit:
            atexit.register(self.save)
            self._saved_at_exit = True
        self._new[key] = value

    def save(self) -> None:
        """Write the strings this process read for the first time (merged with the file
        as it is now); quietly nothing when the folder cannot take them."""
        if not self._new:
            return
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            merged = self._read()
            if len(merged) + len(self._new) > MAX_ENTRIES:
                merged = {}
            merged.update(self._new)
            handle, name = tempfile.mkstemp(dir=self.folder, prefix=".units.", suffix=".part")
            try:
                with os.fdopen(handle, "w", encoding="utf-8") as out:
                    json.dump(merged, out)
                os.replace(name, self.path)
            except BaseException:
                Path(name).unlink(missing_ok=True)
                raise
            self._new = {}
            cutoff = time.time() - STALE_DAYS * 86400.0
            for other in self.folder.glob("*.json"):  # other fingerprints' files
                if other != self.path and other.stat().st_mtime < cutoff:
                    other.unlink(missing_ok=True)
        except OSError:
            pass


_MEMO: UnitMemo | None = None


def memo() -> UnitMemo:
    """The process's memo (made on first use)."""
    global _MEMO
    if _MEMO is None:
        _MEMO = UnitMemo()
    return _MEMO
