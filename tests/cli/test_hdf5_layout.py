"""The output file (PRODUCT.md "The output (HDF5)"): every dataset of the table with its
shape, `units` and `description`; the root attributes; dimension scales; xarray
(engine h5netcdf) opens the groups; the run is written in chunks at
`simulation.output.interval` (the along-string histories at
`simulation.output.string_interval`), and the samples in memory do not grow with the
duration."""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr  # the test extra: xarray with DataTree, and h5netcdf
from typer.testing import CliRunner

import drillsim
from drillsim.cli import app

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"
HORIZONTAL = CONFIGS / "horizontal_well.yaml"
DURATION = 1.0
INTERVAL = 0.01  # the default simulation.output.interval
STRING_INTERVAL = 0.1  # the default simulation.output.string_interval

# PRODUCT.md table: name -> (units, 1 for (nt,), 2 for (nt, nn))
TIME_SERIES = {
    "bit/weight_on_bit": "N",
    "bit/torque_on_bit": "N m",
    "bit/angular_velocity": "rad/s",
    "bit/depth": "m",
    "bit/rate_of_penetration": "m/s",
    "surface/hookload": "N",
    "surface/torque": "N m",
    "surface/top_drive_angular_velocity": "rad/s",
    "surface/block_position": "m",
}
ALONG_STRING = {
    "string/axial_force": "N",
    "string/torque": "N m",
    "string/axial_velocity": "m/s",
    "string/angular_velocity": "rad/s",
    "string/normal_force": "N",
    "string/friction_force": "N",
    "string/stuck": "1",
}


def run(plan: Path, out: Path, *extra: str) -> Path:
    result = CliRunner().invoke(app, ["run", str(plan), "-o", str(out), "--quiet", *extra])
    assert result.exit_code == 0, result.stderr
    return out


@pytest.fixture(scope="module")
def horizontal(tmp_path_factory) -> Path:
    """The horizontal well: it has a mud motor and an agitator."""
    return run(HORIZONTAL, tmp_path_factory.mktemp("h5") / "horizontal.h5",
               "--duration", str(DURATION))


@pytest.fixture(scope="module")
def vertical(tmp_path_factory) -> Path:
    return run(CONFIGS / "vertical_well.yaml", tmp_path_factory.mktemp("h5") / "vertical.h5",
               "--duration", str(DURATION))


@pytest.fixture(params=["horizontal", "vertical"])
def any_run(request) -> Path:
    return request.getfixturevalue(request.param)


# --------------------------------------------------------------------------- datasets
def test_every_dataset_of_the_table(any_run):
    nt = round(DURATION / INTERVAL) + 1  # with the initial sample at t = 0
    nt_string = round(DURATION / STRING_INTERVAL) + 1  # the along-string samples
    with h5py.File(any_run, "r") as f:
        assert f["time"].shape == (nt,)
        assert f["time"].attrs["units"] == "s"
        nn = f["string/md"].shape[0]
        assert f["string/md"].ndim == 1 and nn > 10
        assert f["string/md"].attrs["units"] == "m"
        n_segments = json.loads(f.attrs["resolved_parameters"])["n_nodes"]
        assert nn == n_segments
        for name, units in TIME_SERIES.items():
            assert name in f, f"missing {name}"
            assert f[name].shape == (nt,), name
            assert f[name].attrs["units"] == units, name
        assert f["string/time"].shape == (nt_string,)
        assert f["string/time"].attrs["units"] == "s"
        for name, units in ALONG_STRING.items():
            assert name in f, f"missing {name}"
            assert f[name].shape == (nt_string, nn), name
            assert f[name].attrs["units"] == units, name


def test_every_dataset_has_units_and_description(any_run):
    missing = []

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            for key in ("units", "description"):
                value = obj.attrs.get(key)
                if not isinstance(value, str) or (key == "description" and not value.strip()):
                    missing.append(f"{name}.{key}")

    with h5py.File(any_run, "r") as f:
        f.visititems(visit)
    assert missing == []


def test_motor_and_agitator_when_present(horizontal):
    with h5py.File(horizontal, "r") as f:
        nt = f["time"].shape[0]
        assert "agitator/force" in f and f["agitator/force"].shape == (nt,)
        assert f["agitator/force"].attrs["units"] == "N"
        motor = [k for k in f["motor"]]
        assert motor, "the horizontal well has a mud motor"
        for name in motor:
            assert f["motor"][name].shape == (nt,), name


def test_values_are_physical(vertical):
    with h5py.File(vertical, "r") as f:
        md = f["string/md"][:]
        assert np.all(np.diff(md) > 0)
        assert md[-1] == pytest.approx(1500.0)
        assert np.all(np.isfinite(f["surface/hookload"][:]))
        assert np.all(f["surface/hookload"][:] > 0)
        stuck = f["string/stuck"][:]
        assert set(np.unique(stuck)) <= {0, 1}
        # tension positive: a hanging vertical string is in tension at the top
        assert f["string/axial_force"][-1, 0] > 0


# --------------------------------------------------------------------------- root attributes
def test_root_attributes(horizontal):
    with h5py.File(horizontal, "r") as f:
        attrs = f.attrs
        assert attrs["drillsim_version"] == drillsim.__version__
        assert attrs["config_yaml"] == HORIZONTAL.read_text(encoding="utf-8")  # verbatim
        resolved = json.loads(attrs["resolved_parameters"])
        assert isinstance(resolved, dict) and resolved
        created = datetime.fromisoformat(attrs["created"])
        assert created.year >= 2024
        assert bool(attrs["complete"]) is True
        assert isinstance(json.loads(attrs["references"]), dict)


def test_config_yaml_is_the_file_verbatim_with_overrides(tmp_path):
    """The plan file text, not the text after --set (the overrides are in the
    resolved parameters)."""
    plan = tmp_path / "plan.yaml"
    text = "# a comment the YAML parser drops\n" + HORIZONTAL.read_text(encoding="utf-8")
    plan.write_text(text, encoding="utf-8")
    out = run(plan, tmp_path / "r.h5", "--duration", "0.2",
              "--set", "operation.surface_rpm=70")
    with h5py.File(out, "r") as f:
        assert f.attrs["config_yaml"] == text


# --------------------------------------------------------------------------- dimension scales
def test_dimension_scales(horizontal):
    """Each group's series are attached to the `time` scale of their group (a copy of
    /time, /string/time at the along-string interval), the along-string histories to
    /string/md as well."""
    with h5py.File(horizontal, "r") as f:
        time, md = f["time"], f["string/md"]
        assert h5py.h5ds.is_scale(time.id)
        assert h5py.h5ds.is_scale(md.id)
        for name in TIME_SERIES:
            scales = list(f[name].dims[0].values())
            group = name.split("/")[0]
            assert [s.name for s in scales] == [f"/{group}/time"], name
            np.testing.assert_array_equal(scales[0][()], time[()])
        for name in ALONG_STRING:
            ds = f[name]
            assert [s.name for s in ds.dims[0].values()] == ["/string/time"], name
            assert [s.name for s in ds.dims[1].values()] == ["/string/md"], name


# --------------------------------------------------------------------------- xarray
def test_xarray_opens_the_groups(horizontal):
    with h5py.File(horizontal, "r") as f:
        t = f["time"][:]
        t_string = f["string/time"][:]
        md = f["string/md"][:]
        wob = f["bit/weight_on_bit"][:]
        axial = f["string/axial_force"][:]
        nt, nn = len(t), len(md)

    with xr.open_dataset(horizontal, engine="h5netcdf", group="bit") as bit:
        for name in ("weight_on_bit", "torque_on_bit", "angular_velocity", "depth",
                     "rate_of_penetration"):
            assert bit[name].dims == ("time",), name
            assert bit[name].shape == (nt,)
        assert bit["weight_on_bit"].attrs["units"] == "N"
        assert bit["weight_on_bit"].attrs["description"]
        np.testing.assert_array_equal(bit["weight_on_bit"].values, wob)

    with xr.open_dataset(horizontal, engine="h5netcdf", group="surface") as surface:
        for name in ("hookload", "torque", "top_drive_angular_velocity", "block_position"):
            assert surface[name].dims == ("time",), name
        assert surface["torque"].attrs["units"] == "N m"

    with xr.open_dataset(horizontal, engine="h5netcdf", group="string") as string:
        assert string.sizes["md"] == nn and string.sizes["time"] == len(t_string)
        np.testing.assert_allclose(string["time"].values, t_string)  # time is a coordinate
        np.testing.assert_allclose(string["md"].values, md)  # md is a coordinate
        assert "md" in string.coords
        for name in ("axial_force", "torque", "axial_velocity", "angular_velocity",
                     "normal_force", "friction_force", "stuck"):
            assert string[name].dims == ("time", "md"), name
        np.testing.assert_array_equal(string["axial_force"].values, axial)

    # time is a coordinate of every group (the root holds none: see drillsim.output)
    for group in ("bit", "surface", "motor", "agitator", "energy"):
        with xr.open_dataset(horizontal, engine="h5netcdf", group=group) as ds:
            assert "time" in ds.coords, group
            np.testing.assert_allclose(ds["time"].values, t)


def test_xarray_datatree_labels_the_groups_with_time(horizontal):
    """Each group carries its own `time` coordinate (/string at its own interval), so a
    DataTree opens with every group labelled in seconds."""
    with h5py.File(horizontal, "r") as f:
        t = f["time"][:]
        t_string = f["string/time"][:]
    tree = xr.open_datatree(horizontal, engine="h5netcdf")
    try:
        bit = tree["bit"].to_dataset()
        np.testing.assert_allclose(bit["time"].values, t)
        string = tree["string"].to_dataset()
        assert string["axial_force"].dims == ("time", "md")
        np.testing.assert_allclose(string["time"].values, t_string)
    finally:
        tree.close()


def test_xarray_opens_an_incomplete_run(tmp_path):
    out = tmp_path / "blowup.h5"
    result = CliRunner().invoke(app, [
        "run", str(HORIZONTAL), "-o", str(out), "--duration", "3", "--quiet",
        "--set", "simulation.integrator.dt=0.01", "--set", "simulation.integrator.force=true",
        # the soft-string normal force: with the helical contact force (the default
        # since issue 15) the divergence is slower and not non-finite within 3 s
        "--set", "simulation.buckling=none"])
    assert result.exit_code == 3, result.stderr
    with h5py.File(out, "r") as f:
        nt = f["string/time"].shape[0]
        assert bool(f.attrs["complete"]) is False
    with xr.open_dataset(out, engine="h5netcdf", group="string") as string:
        assert string.sizes["time"] == nt


# --------------------------------------------------------------------------- chunked writing
@pytest.mark.parametrize("interval", [0.01, 0.05])
def test_sample_count_at_the_output_interval(tmp_path, interval):
    duration = 10.0
    out = run(HORIZONTAL, tmp_path / "ten.h5", "--duration", str(duration),
              "--set", f"simulation.output.interval={interval}")
    n_expected = round(duration / interval) + 1
    with h5py.File(out, "r") as f:
        t = f["time"][:]
        assert len(t) == n_expected
        np.testing.assert_allclose(t, np.arange(n_expected) * interval, rtol=0, atol=1e-9)
        every = round(STRING_INTERVAL / interval)  # the along-string samples
        assert f["string/axial_force"].shape[0] == (n_expected - 1) // every + 1
        np.testing.assert_array_equal(f["string/time"][:], t[::every])
        assert f["string/axial_force"].chunks is not None  # extendible, chunked datasets
        assert f["string/axial_force"].maxshape[0] is None
        integrator = json.loads(f.attrs["integrator"])
        assert integrator["output_interval"] == pytest.approx(interval)


CHUNK_LIMIT = 5000  # drillsim.simulation caps a chunk at 5000 samples


def test_memory_does_not_grow_with_duration(tmp_path, monkeypatch):
    """The samples in memory are bounded by a chunk, not by the duration: the solver is
    asked for at most CHUNK_LIMIT samples at a time and each chunk is appended to the file
    before the next is computed. A run of 60 s (6001 samples, more than one chunk can
    hold) needs at least two chunks of the run loop whatever the machine's speed. (The
    peak memory itself is a figure of scripts/bench.py.)"""
    from drillsim import output, simulation
    from drillsim.config.loader import load_plan
    from drillsim.solvers.fixed import FixedStepSolver

    events = []  # ("compute", m) and ("write", m) in the order they happen
    real_chunk, real_append = FixedStepSolver.run_chunk, output.RunWriter.append

    def run_chunk(self, m, **kw):
        events.append(("compute", m))
        return real_chunk(self, m, **kw)

    def append(self, time, *rest):
        events.append(("write", len(time)))
        return real_append(self, time, *rest)

    monkeypatch.setattr(FixedStepSolver, "run_chunk", run_chunk)
    monkeypatch.setattr(output.RunWriter, "append", append)
    duration = 60.0
    samples = round(duration / INTERVAL) + 1
    assert samples > CHUNK_LIMIT
    out = tmp_path / "run60.h5"
    simulation.run(load_plan(HORIZONTAL), out, overwrite=True, duration=duration)
    with h5py.File(out, "r") as f:
        assert f["time"].shape[0] == samples
    computed = [m for kind, m in events if kind == "compute" and m > 0]
    written = [m for kind, m in events if kind == "write"]
    assert max(computed) <= CHUNK_LIMIT
    assert sum(written) == samples and written[0] == 1  # the initial sample on its own
    assert len(computed) >= 2
    # every chunk goes to disk before the next one is computed
    loop = [e for e in events if e[1] > 0][1:]  # after the compile call and first sample
    assert loop == [e for pair in zip([("compute", m) for m in computed],
                                      [("write", m) for m in computed]) for e in pair]
