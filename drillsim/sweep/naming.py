"""Case names and hashes: file-safe deterministic names from a case's overrides, and the
configuration hash that tells a finished case file from a stale one."""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path

from drillsim.paths import resolve_relative

MAX_NAME = 120  # characters of a case name (the file name adds ".h5")


def canonical_json(obj: object) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                      default=str)


def _short_hash(obj: object, n: int = 8) -> str:
    return hashlib.sha256(canonical_json(obj).encode()).hexdigest()[:n]


def _value_label(value: object) -> str:
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, float):
        text = repr(value)
    elif isinstance(value, str):
        text = value
    elif value is None:
        text = "null"
    elif isinstance(value, list):
        text = "-".join(_value_label(v) for v in value)
    else:
        text = json.dumps(value, separators=(",", ""), ensure_ascii=True)
    text = re.sub(r"\s+", "", text)
    text = re.sub(r"[^A-Za-z0-9._+-]+", "-", text)
    return re.sub(r"__+", "_", text) or "_"  # "__" separates the overrides


def _key_labels(keys: Sequence[str]) -> dict[str, str]:
    """The shortest dotted suffix of each key that no other key shares."""
    labels = {}
    for key in keys:
        parts = key.split(".")
        for n in range(1, len(parts) + 1):
            suffix = ".".join(parts[-n:])
            if not any(o != key and (o == suffix or o.endswith("." + suffix)) for o in keys):
                break
        labels[key] = re.sub(r"[^A-Za-z0-9._+-]+", "-", suffix)
    return labels


def case_names(override_maps: Sequence[dict], keys: Sequence[str]) -> list[str]:
    """File-safe, deterministic names: ``surface_rpm=40__wob_setpoint=40kN``.

    A name lists the overrides that differ between cases (all of them when none do;
    ``base`` for a case without overrides). A name longer than MAX_NAME is cut and gets
    a hash of its overrides; so do names that would otherwise collide.
    """
    varying = [k for k in keys
               if len({canonical_json(m.get(k, "\0absent")) for m in override_maps}) > 1]
    labels = _key_labels(list(keys))
    names = []
    for m in override_maps:
        shown = [k for k in varying if k in m] or [k for k in keys if k in m]
        name = "__".join(f"{labels[k]}={_value_label(m[k])}" for k in shown) or "base"
        if len(name) > MAX_NAME:
            name = name[: MAX_NAME - 10].rstrip("_-.") + "_" + _short_hash(m)
        names.append(name)
    seen: dict[str, int] = {}
    for name in names:
        seen[name.lower()] = seen.get(name.lower(), 0) + 1
    return [f"{n}_{_short_hash(m)}" if seen[n.lower()] > 1 else n
            for n, m in zip(names, override_maps)]


@lru_cache(maxsize=1)
def code_digest() -> str:
    """Hash of every .py file of the drillsim package (as the numba cache folder is
    keyed): a case file written by other code is not a finished case of this code."""
    package = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        digest.update(source.relative_to(package).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()


def config_hash(loaded) -> str:
    """Hash of a case's configuration: the validated plan in SI (so '80 kN' and 80000
    agree, comments do not count), the contents of the files it names, and the code
    that computes it (code_digest). Without the code, a rerun after a change of drillsim
    reused the case files of the old code, and the study tables written from them
    (scripts/run_studies.py) no longer came from the code."""
    h = hashlib.sha256()
    h.update(code_digest().encode())
    h.update(canonical_json(loaded.plan.model_dump(mode="json")).encode())
    names = []
    if loaded.plan.trajectory.survey_file:
        names.append(loaded.plan.trajectory.survey_file)
    names += [c.force_table for c in loaded.plan.string if getattr(c, "force_table", None)]
    for name in names:
        h.update(b"\0" + str(name).encode() + b"\0")
        try:
            h.update(resolve_relative(name, loaded.base_dir).read_bytes())
        except OSError:
            pass
    return h.hexdigest()[:16]
