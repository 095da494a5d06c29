"""output_guard.rewrite_atomically names what is gone when the run's file cannot be
opened for its next write: the folder (removed or renamed during the run) or the file
alone; the file of a folder that went away between the writer's own check and the write
is reported as the folder, as the writer's check reports it (tests/hardening/test_faults
runs the same fault against a live run, where either moment can be hit)."""

from __future__ import annotations

import shutil

import h5py
import pytest

from drillsim.output_guard import identity_of, rewrite_atomically


def _file(path):
    with h5py.File(path, "w") as f:
        f.attrs["x"] = 1
    return identity_of(path)


def test_a_vanished_folder_is_named_as_the_folder(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    identity = _file(folder / "run.h5")
    shutil.rmtree(folder)
    with pytest.raises(FileNotFoundError, match="the output folder no longer exists"):
        rewrite_atomically(folder / "run.h5", identity, lambda f: None)


def test_a_deleted_file_is_named_as_the_file(tmp_path):
    path = tmp_path / "run.h5"
    identity = _file(path)
    path.unlink()
    with pytest.raises(FileNotFoundError, match="deleted during the run"):
        rewrite_atomically(path, identity, lambda f: None)


def test_a_write_applies_the_edit(tmp_path):
    path = tmp_path / "run.h5"
    identity = _file(path)
    new_identity, _ = rewrite_atomically(path, identity, lambda f: f.attrs.create("y", 2))
    with h5py.File(path) as f:
        assert f.attrs["y"] == 2 and f.attrs["x"] == 1
    assert new_identity == identity_of(path) != identity
