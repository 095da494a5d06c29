"""HDF5 time histories, written in chunks while the run goes (PRODUCT.md "The output").

Layout: /time is the time dimension scale, /string/md the node dimension scale; every
dataset carries `units` and `description`. Root attributes: drillsim_version,
config_yaml (verbatim), resolved_parameters (JSON, SI), created, complete (set true
last), integrator settings and the references of the sub-models.

Crash safety: the file is open only while a chunk is appended (milliseconds every
~0.25 s of wall time) and closed in between, so a process killed while it computes
(SIGKILL, power loss) leaves a closed, consistent file holding every chunk written so
far, with complete = false. The empty layout is written under a temporary name and
renamed into place, so the file never exists half-made. Before each append the free
space is checked: a full disk stops the run (OSError) with the file as the last append
left it. SIGINT/SIGTERM are handled by drillsim.simulation, which stops between chunks.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import h5py
import numpy as np

from drillsim import __version__
from drillsim import layout as L

# (group/name, layout channel, units, description), all from the declaration in
# drillsim.layout.tables: bit/ and surface/ always, motor/ and agitator/ when present
SCALAR_CHANNELS = L.rows_of(L.tables.OUTPUTS, "bit/") + L.rows_of(L.tables.OUTPUTS, "surface/")
MOTOR_CHANNELS = L.rows_of(L.tables.OUTPUTS, "motor/")
AGITATOR_CHANNELS = L.rows_of(L.tables.OUTPUTS, "agitator/")
NODE_CHANNELS = L.rows_of(L.tables.NODE_OUTPUTS)
_MECH = L.tables.MECHANICAL_ENERGY
ENERGY_CHANNELS = L.rows_of(L.tables.ENERGY) + [
    (_MECH.dataset, None, _MECH.unit, _MECH.description)]
_DEPTH = L.tables.BIT_DEPTH


def check_writable(path: Path, overwrite: bool) -> None:
    """Raise OSError/FileExistsError before the run if `path` cannot be written."""
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists; use --overwrite to replace it")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.exists():
        raise FileNotFoundError(f"output folder {folder} does not exist")
    probe = folder / f".{path.name}.probe"
    with open(probe, "wb") as fh:
        fh.write(b"x")
    probe.unlink()


@dataclass
class RunWriter:
    """Appends chunks of samples to an HDF5 file, opening it only for each append."""

    path: Path
    n_nodes: int
    motor: bool
    agitator: bool
    rows: int = 0
    chunk: int = 256  # rows per HDF5 chunk
    # extra per-sample series (name, units, description, dtype), given at creation and
    # appended by name: a program's phase and set points, replayed recordings
    series: tuple = ()

    # left free on the disk after every append, for the closing attributes (the error,
    # the energy audit) and the metadata an append adds
    SPACE_RESERVE = 512 * 1024

    @classmethod
    def create(cls, path: Path, md_nodes: np.ndarray, config_yaml: str, resolved: dict,
               settings: dict, motor: bool, agitator: bool, chunk: int = 256,
               series: tuple = ()) -> "RunWriter":
        # the layout is written under a temporary name and renamed into place when it is
        # complete: a process killed meanwhile leaves no half-made file at `path`
        path = Path(path)
        part = path.with_name(f".{path.name}.{os.getpid()}.part")
        try:
            writer = cls._create_layout(part, md_nodes, config_yaml, resolved, settings,
                                        motor, agitator, chunk, tuple(series))
            os.replace(part, path)
        finally:
            part.unlink(missing_ok=True)
        writer.path = path
        return writer

    @classmethod
    def _create_layout(cls, path: Path, md_nodes, config_yaml, resolved, settings, motor,
                       agitator, chunk, series=()) -> RunWriter:
        f = h5py.File(path, "w")
        f.attrs["drillsim_version"] = __version__
        f.attrs["config_yaml"] = config_yaml
        f.attrs["resolved_parameters"] = json.dumps(resolved)
        f.attrs["created"] = datetime.now(timezone.utc).isoformat()
        f.attrs["complete"] = False
        f.attrs["integrator"] = json.dumps(settings)
        f.attrs["references"] = json.dumps(resolved.get("references", {}))
        n = len(md_nodes)
        time = f.create_dataset("time", shape=(0,), maxshape=(None,), dtype="f8",
                                chunks=(chunk,))
        time.attrs["units"] = "s"
        time.attrs["description"] = "simulated time"
        time.make_scale("time")
        string = f.require_group("string")
        md = string.create_dataset("md", data=np.asarray(md_nodes, dtype="f8"))
        md.attrs["units"] = "m"
        md.attrs["description"] = "measured depth of each node (bottom of its segment)"
        md.make_scale("md")
        writer = cls(Path(path), n, motor, agitator, chunk=chunk)
        for name, _, units, desc in writer._scalar_channels() + ENERGY_CHANNELS:
            writer._create(f, name, (0,), (None,), (chunk,), units, desc)
        writer._create(f, _DEPTH.dataset, (0,), (None,), (chunk,), _DEPTH.unit,
                       _DEPTH.description)
        for name, _, units, desc in NODE_CHANNELS:
            # along-string histories in float32 (7 digits): half the size, no compression
            # cost in the run loop; the scalar channels stay float64
            writer._create(f, name, (0, n), (None, n), (chunk, n), units, desc,
                           dtype="i1" if name.endswith("stuck") else "f4")
        writer.series = series
        for name, units, desc, dtype in series:
            writer._create(f, name, (0,), (None,), (chunk,), units, desc, dtype=dtype)
        f.close()
        return writer

    def _scalar_channels(self):
        channels = list(SCALAR_CHANNELS)
        if self.motor:
            channels += MOTOR_CHANNELS
        if self.agitator:
            channels += AGITATOR_CHANNELS
        return channels

    @staticmethod
    def _create(f, name, shape, maxshape, chunks, units, desc, dtype="f8"):
        ds = f.create_dataset(name, shape=shape, maxshape=maxshape, chunks=chunks, dtype=dtype)
        ds.attrs["units"] = units
        ds.attrs["description"] = desc
        ds.dims[0].attach_scale(f["time"])
        if len(shape) == 2:
            ds.dims[1].attach_scale(f["string/md"])

    def append(self, time: np.ndarray, out: np.ndarray, onode: np.ndarray,
               energy: np.ndarray, mech: np.ndarray, bit_depth: np.ndarray,
               series: dict | None = None) -> None:
        m = len(time)
        if m == 0:
            return
        start = self.rows
        end = start + m
        self._check_space(start, end)

        # "r+": a file deleted during the run is an error, not silently created anew
        with h5py.File(self.path, "r+") as f:

            def put(name, values):
                ds = f[name]
                ds.resize(end, axis=0)
                ds[start:end] = values

            put("time", time)
            for name, ch, _, _ in self._scalar_channels():
                put(name, out[ch, :m])
            put(_DEPTH.dataset, bit_depth[:m])
            for name, ch, _, _ in NODE_CHANNELS:
                put(name, onode[ch, :m, :])
            for name, ch, _, _ in ENERGY_CHANNELS:
                put(name, mech[:m] if ch is None else energy[:m, ch])
            for name, *_ in self.series:
                put(name, series[name][:m])
        self.rows = end

    def _check_space(self, start: int, end: int) -> None:
        """Raise OSError(ENOSPC) before an append that would not fit on the disk: HDF5
        does not report a failed chunk write until the file is closed (and then only as
        ignored exceptions), so a full disk would leave a broken file. Checked first, the
        file stays as the last append left it, readable."""
        folder = self.path.parent
        if not folder.is_dir():
            raise FileNotFoundError(errno.ENOENT, "the output folder no longer exists",
                                    str(folder))
        if not self.path.is_file():
            raise FileNotFoundError(errno.ENOENT, "the output file was deleted during the run",
                                    str(self.path))
        chunk = self.chunk
        new_chunks = -(-end // chunk) - (-(-start // chunk))  # ceil(end/c) - ceil(start/c)
        if new_chunks <= 0:
            return
        n_scalar = (len(self._scalar_channels()) + len(ENERGY_CHANNELS) + 2  # + time, depth
                    + len(self.series))
        row_bytes = 8 * n_scalar + self.n_nodes * sum(
            1 if name.endswith("stuck") else 4 for name, *_ in NODE_CHANNELS)
        need = new_chunks * chunk * row_bytes + self.SPACE_RESERVE
        free = shutil.disk_usage(folder).free
        if free < need:
            raise OSError(errno.ENOSPC,
                          f"No space left on device: {free / 1e6:.2f} MB free in {folder}, "
                          f"the next {new_chunks * chunk} samples need {need / 1e6:.2f} MB",
                          str(self.path))

    def finish(self, complete: bool, attrs: dict) -> None:
        with h5py.File(self.path, "r+") as f:
            for key, value in attrs.items():
                f.attrs[key] = value if not isinstance(value, (dict, list)) else json.dumps(value)
            f.attrs["complete"] = bool(complete)
