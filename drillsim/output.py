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

# (group/name, layout channel, units, description)
SCALAR_CHANNELS = [
    ("bit/weight_on_bit", L.O_WOB, "N", "weight on bit: contact force of the rock on the bit"),
    ("bit/torque_on_bit", L.O_TOB, "N m", "torque on bit from the rock"),
    ("bit/angular_velocity", L.O_BIT_OMEGA, "rad/s", "bit rotary speed (rotor with a mud motor)"),
    ("bit/rate_of_penetration", L.O_ROP, "m/s", "rate at which the rock face advances"),
    ("bit/in_contact", L.O_CONTACT, "1", "1 while the bit touches the rock, 0 bouncing/off bottom"),
    ("bit/penetration", L.O_PENETRATION, "m", "bit position minus the mean rock face (on bottom: about WOB / contact stiffness)"),
    ("surface/hookload", L.O_HOOKLOAD, "N", "hookload as measured: drill-line force - hook weight + rig.block_weight"),
    ("surface/torque", L.O_SURF_TORQUE, "N m", "torque transmitted by the quill into the string"),
    ("surface/top_drive_angular_velocity", L.O_TD_OMEGA, "rad/s", "quill rotary speed"),
    ("surface/block_position", L.O_BLOCK_POS, "m", "travelling-block displacement, downhole positive"),
]
MOTOR_CHANNELS = [
    ("motor/differential_pressure", L.O_MOTOR_DP, "Pa", "pressure drop across the power section"),
    ("motor/torque", L.O_MOTOR_TORQUE, "N m", "torque of the power section on the rotor"),
    ("motor/rotor_relative_speed", L.O_ROTOR_REL, "rad/s", "rotor speed relative to the housing"),
]
AGITATOR_CHANNELS = [
    ("agitator/force", L.O_AG_FORCE, "N", "axial force of the agitator on the string, downhole positive"),
]
NODE_CHANNELS = [
    ("string/axial_force", L.ON_AXIAL_FORCE, "N", "effective axial force at the node (mean of the springs around it), tension positive"),
    ("string/torque", L.ON_TORQUE, "N m", "torque at the node (mean of the springs around it)"),
    ("string/axial_velocity", L.ON_AXIAL_VEL, "m/s", "axial velocity, downhole positive"),
    ("string/angular_velocity", L.ON_ANG_VEL, "rad/s", "rotary speed"),
    ("string/normal_force", L.ON_NORMAL, "N", "wall normal force on the segment (soft-string, instantaneous)"),
    ("string/friction_force", L.ON_FRICTION, "N", "axial component of the wall friction force on the pipe, downhole positive"),
    ("string/friction_torque", L.ON_FRICTION_TORQUE, "N m", "wall friction torque on the pipe"),
    ("string/stuck", L.ON_STUCK, "1", "1 where the wall contact is sticking"),
]
ENERGY_CHANNELS = [
    ("energy/top_drive_work", L.E_TOP_DRIVE, "J", "cumulative work of the top drive on the string"),
    ("energy/block_work", L.E_BLOCK, "J", "cumulative work of the drawworks through the drill line"),
    ("energy/agitator_work", L.E_AGITATOR, "J", "cumulative work of the agitator force"),
    ("energy/gravity_work", L.E_GRAVITY, "J", "cumulative work of buoyed gravity"),
    ("energy/friction_dissipation", L.E_FRICTION, "J", "cumulative energy dissipated at the wall contacts"),
    ("energy/damping_dissipation", L.E_DAMPING, "J", "cumulative energy dissipated in dampers"),
    ("energy/bit_work", L.E_BIT, "J", "cumulative work of the bit on the rock"),
    ("energy/motor_work", L.E_MOTOR, "J", "cumulative mechanical work of the mud motor"),
    ("energy/mechanical_energy", None, "J", "kinetic + elastic energy of the string, hook and rotor"),
]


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

    # left free on the disk after every append, for the closing attributes (the error,
    # the energy audit) and the metadata an append adds
    SPACE_RESERVE = 512 * 1024

    @classmethod
    def create(cls, path: Path, md_nodes: np.ndarray, config_yaml: str, resolved: dict,
               settings: dict, motor: bool, agitator: bool, chunk: int = 256) -> "RunWriter":
        # the layout is written under a temporary name and renamed into place when it is
        # complete: a process killed meanwhile leaves no half-made file at `path`
        path = Path(path)
        part = path.with_name(f".{path.name}.{os.getpid()}.part")
        try:
            writer = cls._create_layout(part, md_nodes, config_yaml, resolved, settings,
                                        motor, agitator, chunk)
            os.replace(part, path)
        finally:
            part.unlink(missing_ok=True)
        writer.path = path
        return writer

    @classmethod
    def _create_layout(cls, path: Path, md_nodes, config_yaml, resolved, settings, motor,
                       agitator, chunk) -> RunWriter:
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
        writer._create(f, "bit/depth", (0,), (None,), (chunk,), "m", "measured depth of the bit")
        for name, _, units, desc in NODE_CHANNELS:
            # along-string histories in float32 (7 digits): half the size, no compression
            # cost in the run loop; the scalar channels stay float64
            writer._create(f, name, (0, n), (None, n), (chunk, n), units, desc,
                           dtype="i1" if name.endswith("stuck") else "f4")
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
               energy: np.ndarray, mech: np.ndarray, bit_depth: np.ndarray) -> None:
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
            put("bit/depth", bit_depth[:m])
            for name, ch, _, _ in NODE_CHANNELS:
                put(name, onode[ch, :m, :])
            for name, ch, _, _ in ENERGY_CHANNELS:
                put(name, mech[:m] if ch is None else energy[:m, ch])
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
        n_scalar = len(self._scalar_channels()) + len(ENERGY_CHANNELS) + 2  # + time, depth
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
