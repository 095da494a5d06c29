"""The memo of unit strings (drillsim.unit_memo): a string read before gives pint's value
to the bit without pint, a note or an error is never kept, a damaged or unwritable memo
only means pint is asked again, and a plan whose strings are all known starts without
importing pint (issue 16's start-up: about 0.2 s of a cached one-second run)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from drillsim import unit_memo, units
from drillsim.units import UnitNotice, UnitParseError, to_plan_unit

ROOT = Path(__file__).resolve().parents[2]
HORIZONTAL = ROOT / "configs" / "horizontal_well.yaml"


@pytest.fixture
def memo(tmp_path, monkeypatch):
    """A memo of this test's own, in tmp_path."""
    fresh = unit_memo.UnitMemo(folder=tmp_path / "units", fingerprint="test")
    monkeypatch.setattr(unit_memo, "_MEMO", fresh)
    return fresh


def _without_pint(monkeypatch):
    """Make any further use of pint fail the test."""
    def refuse(*args, **kwargs):
        raise AssertionError("pint was asked for a string the memo holds")
    monkeypatch.setattr(units, "registry", refuse)
    monkeypatch.setattr(units, "_pint", refuse)


@pytest.mark.parametrize("text, kind", [
    ("8.835 in", "length"), ("9.6 ppg", "density"), ("10 deg/30m", "dogleg"),
    ("400 gpm", "flow_rate"), ("20 cp", "viscosity"), ("1 rev/s", "rotary_speed"),
    ("13.5 klbf", "force"), ("0.2", "speed"),
])
def test_a_known_string_gives_pints_value_to_the_bit_without_pint(memo, monkeypatch,
                                                                    text, kind):
    first = to_plan_unit(text, kind)  # through pint
    memo.save()
    # a new process's memo: read back from the file
    monkeypatch.setattr(unit_memo, "_MEMO", unit_memo.UnitMemo(memo.folder, "test"))
    _without_pint(monkeypatch)
    again = to_plan_unit(text, kind)
    assert again == first and again.hex() == first.hex()


def test_the_same_text_of_another_kind_is_another_entry(memo, monkeypatch):
    assert to_plan_unit("2 min", "time") == 120.0
    with pytest.raises(UnitParseError, match="wrong dimension"):
        to_plan_unit("2 min", "length")


def test_a_noted_string_is_not_kept_and_notes_every_time(memo):
    for _ in range(2):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            to_plan_unit("13.5 klb", "force")
        assert any(issubclass(w.category, UnitNotice) for w in caught)
    assert memo.get("force", "13.5 klb") is None


@pytest.mark.parametrize("text", ["1,5 m", "12 furlongs per fortnight", "1e999 m"])
def test_an_error_is_not_kept(memo, text):
    for _ in range(2):
        with pytest.raises(UnitParseError):
            to_plan_unit(text, "length")
    assert memo.get("length", text) is None


def test_numbers_do_not_go_into_the_memo(memo):
    assert to_plan_unit(4.5, "length") == 4.5
    memo.save()
    assert not memo.path.exists()


def test_a_damaged_memo_file_is_read_as_empty(memo, monkeypatch):
    memo.folder.mkdir(parents=True)
    memo.path.write_text("{not json")
    value = to_plan_unit("4.5 in", "length")
    assert value == pytest.approx(0.1143, rel=1e-15)
    memo.save()  # and replaced by a good one
    assert json.loads(memo.path.read_text()) == {"length\x1f4.5 in": value}
    # entries of the wrong type are dropped, the others kept
    memo.path.write_text(json.dumps({"length\x1f4.5 in": "0.1143", "length\x1f1 m": 1.0}))
    fresh = unit_memo.UnitMemo(memo.folder, "test")
    assert fresh.get("length", "4.5 in") is None and fresh.get("length", "1 m") == 1.0


def test_an_unwritable_folder_only_means_pint_again(tmp_path, monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    stuck = unit_memo.UnitMemo(folder=blocker / "units", fingerprint="test")
    monkeypatch.setattr(unit_memo, "_MEMO", stuck)
    assert to_plan_unit("30 ft", "length") == pytest.approx(9.144, rel=1e-15)
    stuck.save()  # cannot make the folder: nothing raised, nothing written
    assert not (blocker / "units").exists()


def test_another_fingerprint_reads_its_own_file_and_a_stale_one_goes(tmp_path):
    folder = tmp_path / "units"
    old = unit_memo.UnitMemo(folder, "old")
    old.put("length", "1 ft", 0.3048)
    old.save()
    new = unit_memo.UnitMemo(folder, "new")
    assert new.get("length", "1 ft") is None  # another units.py or pint: asked again
    new.put("length", "2 ft", 0.6096)
    new.save()
    # two versions in use keep a file each
    assert sorted(p.name for p in folder.glob("*.json")) == ["new.json", "old.json"]
    # a file not written for STALE_DAYS goes at the next write of another
    long_ago = time.time() - (unit_memo.STALE_DAYS + 1) * 86400.0
    os.utime(folder / "old.json", (long_ago, long_ago))
    new.put("length", "3 ft", 0.9144)
    new.save()
    assert sorted(p.name for p in folder.glob("*.json")) == ["new.json"]


def test_the_fingerprint_follows_units_py_and_pint(tmp_path, monkeypatch):
    first = unit_memo._fingerprint()
    assert first == unit_memo._fingerprint() and len(first) == 16
    # another units.py (a changed spelling rule)
    edited = tmp_path / "units.py"
    edited.write_bytes(unit_memo.UNITS_SOURCE.read_bytes() + b"# edited\n")
    monkeypatch.setattr(unit_memo, "UNITS_SOURCE", edited)
    second = unit_memo._fingerprint()
    assert second != first
    # another pint (an upgrade rewrites its __init__.py)
    import importlib.util

    spec = importlib.util.find_spec("pint")
    other = tmp_path / "__init__.py"
    other.write_bytes(Path(spec.origin).read_bytes() + b"\n")
    real_find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: importlib.util.spec_from_file_location(name, other)
                        if name == "pint" else real_find_spec(name, *a))
    assert unit_memo._fingerprint() not in (first, second)


def test_processes_merge_their_strings(tmp_path):
    folder = tmp_path / "units"
    a = unit_memo.UnitMemo(folder, "test")
    b = unit_memo.UnitMemo(folder, "test")
    a.get("length", "x")  # both read the (empty) file first
    b.get("length", "x")
    a.put("length", "1 ft", 0.3048)
    b.put("length", "2 ft", 0.6096)
    a.save()
    b.save()
    assert json.loads((folder / "test.json").read_text()) == {
        "length\x1f1 ft": 0.3048, "length\x1f2 ft": 0.6096}


def test_a_plan_read_before_starts_without_pint(tmp_path):
    """Two fresh processes load and prepare the shipped plan with one cache folder: the
    first imports pint, the second does not, and both build the same model."""
    import numba

    import drillsim.kernels  # noqa: F401  (sets numba's cache folder)

    env = dict(os.environ)
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")  # the memo's folder: empty
    env["NUMBA_CACHE_DIR"] = numba.config.CACHE_DIR  # the kernels' cache as it is
    code = ("import sys, hashlib\n"
            "from drillsim.config.loader import load_plan\n"
            "from drillsim.simulation import prepare\n"
            f"model = prepare(load_plan({str(HORIZONTAL)!r}))\n"
            "print('pint' in sys.modules,"
            " hashlib.sha256(model.NP.tobytes() + model.SP.tobytes()).hexdigest())\n")
    runs = [subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT, text=True,
                           capture_output=True, check=True).stdout.split() for _ in range(2)]
    assert runs[0][0] == "True" and runs[1][0] == "False"
    assert runs[0][1] == runs[1][1]
