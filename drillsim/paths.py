"""Relative file names, resolved in one place.

A file named in an input file (a study's base plan and output folder, a plan's survey
file or agitator force table) is read from the folder of the file that names it, not
from the current folder; ``~`` is the user's home. This is that rule, once.
"""

from __future__ import annotations

from pathlib import Path


def resolve_relative(value: str | Path, base_folder: str | Path | None) -> Path:
    """`value` as a path: ``~`` expanded; a relative path joined to `base_folder`.

    The result is not made absolute or free of ``..`` (messages show the path as joined);
    call ``.resolve()`` on it for that. With `base_folder` None a relative path stays
    relative (to the current folder).
    """
    path = Path(value).expanduser()
    if path.is_absolute() or base_folder is None:
        return path
    return Path(base_folder) / path
