"""HDF5 time histories, written in chunks while the run goes (PRODUCT.md "The output").

Layout: /time holds the time of every sample; every group of time series (bit,
surface, energy, and motor, agitator when present) holds its own copy, `<group>/time`,
as the dimension scale its series are attached to, and /string holds the along-string
histories at their own, coarser interval (simulation.output.string_interval) with
their time in /string/time and the node depths in /string/md. Every dataset carries
`units`, `description` and the CF `long_name`. Root attributes: drillsim_version,
config_yaml (verbatim), resolved_parameters (JSON, SI), created, complete (set true
last), integrator settings and the references of the sub-models.

netCDF view (h5netcdf, xarray, ncdump): each group is a self-contained dataset whose
`time` coordinate shadows the root dimension, so `open_dataset(group="bit")` and
`open_datatree` select by seconds (and metres in /string) although /string is sampled
less often. /time stays a dimension scale for h5py readers but is marked, in the
netCDF-4 convention, as a dimension without a coordinate variable: a root coordinate
`time` of the bit rate would not align with /string's time in a DataTree.

Compact: time series are chunked and compressed (gzip with the shuffle filter, which
every HDF5 reader has), every chunk written once, so the file holds no dead space.

Crash safety: the file is never modified in place. Each write copies it to an unnamed
file in the same folder (a reflink where the file system has them), appends the new
samples there and renames the copy over the file (output_guard.rewrite_atomically), so a
process killed at any moment (SIGKILL, power loss after the rename reached the disk)
leaves at the output path a closed, consistent file, either the one before the write or
the one after it, with complete = false. (Appending in place cannot promise that: HDF5
writes its index and superblock when the file is closed, and a kill in between left a
file h5py could not open.) Because each write copies the file, writes are spaced by
wall time (CHECKPOINT_SECONDS, and their copying at most CHECKPOINT_COST_FRACTION of
the run's wall time; the first block is written as soon as it is complete); the samples
in between wait in memory (at most PENDING_BYTES_MAX), so a SIGKILL
loses at most the samples of the last quarter second or so of wall time; every orderly end
(complete, SIGINT/SIGTERM, a failure) writes them with the closing attributes. Samples
are written in whole blocks of `block` rows (about 1000 samples, one compressed HDF5
chunk of every dataset), each chunk once, so the file holds no dead space. The empty
layout is written under a temporary name and renamed into place, so the file never
exists half-made. Before each write the free space is checked (the new samples and the
copy): a full disk stops the run (OSError) with the file as the last write left it.
SIGINT/SIGTERM are handled by drillsim.simulation, which stops between chunks.
"""

from __future__ import annotations

import errno
import json
import math
import os
import shutil
import time as _time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from functools import lru_cache
from pathlib import Path

import deflate
import h5py
import numpy as np

from drillsim import __version__
from drillsim import layout as L
from drillsim import output_guard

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

# groups whose time series are at the full output rate, each with its `time` scale
FULL_RATE_GROUPS = ("bit", "surface", "energy")
# the netCDF-4 marker of a dimension scale that is not a coordinate variable
NETCDF_DIMENSION_ONLY = "This is a netCDF dimension but not a netCDF variable."
# deflate level 1 as libdeflate writes it: the files are as small as zlib's level 4 left
# them (within 1 %) and compress about 3x faster (scripts/bench.py, docs/api.md)
COMPRESSION = {"compression": "gzip", "compression_opts": 1, "shuffle": True}
BLOCK_SAMPLES = 1024  # output samples per written block (and HDF5 chunk), about
STRING_CHUNK_BYTES_MAX = 1 << 20  # raw bytes of an along-string chunk at most
DEFAULT_STRING_INTERVAL = 0.1  # s, simulation.output.string_interval when unset
PRECISIONS = {"float64": "f8", "float32": "f4"}
# kept in float64 whatever the precision: the coordinates and the bit depth (MD in
# float32 resolves only 0.2 mm at 3000 m, less than the advance of a sample)
FLOAT64_ALWAYS = ("time", _DEPTH.dataset)


def string_every(interval: float, string_interval: float | None) -> int:
    """Output samples per along-string sample: string_interval / interval, a whole number
    (the schema checks an explicit value); unset, the nearest multiple of `interval` to
    DEFAULT_STRING_INTERVAL, at least 1."""
    target = DEFAULT_STRING_INTERVAL if string_interval is None else string_interval
    return max(1, round(target / interval))


def check_writable(path: Path, overwrite: bool) -> None:
    """Raise OSError/FileExistsError before the run if `path` cannot be written."""
    if path.exists() and not overwrite:
        raise FileExistsError(f"{path} exists; use --overwrite to replace it")
    output_guard.check_replaceable(path)  # a device, FIFO, folder or symlink: never
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.exists():
        raise FileNotFoundError(f"output folder {folder} does not exist")
    # created with O_EXCL | O_NOFOLLOW under a random name: a planted symlink is not used
    output_guard.probe_writable(folder, path.name)


def block_rows(every: int, n_nodes: int) -> tuple[int, int]:
    """(output samples, along-string samples) per written block: about BLOCK_SAMPLES
    output samples, a whole number of along-string samples, the along-string chunk at
    most STRING_CHUNK_BYTES_MAX."""
    along = max(1, round(BLOCK_SAMPLES / every))
    along = max(1, min(along, STRING_CHUNK_BYTES_MAX // (4 * max(1, n_nodes))))
    return every * along, along


# along-string codes (stuck flag, buckling state) as int8, every other history float32
INT8_NODE_CHANNELS = ("string/stuck", "string/buckling")


def node_dtype(name: str) -> str:
    """The HDF5 type of an along-string history."""
    return "i1" if name in INT8_NODE_CHANNELS else "f4"


@dataclass(frozen=True)
class ChunkLayout:
    """What `write_chunks` needs to know of a dataset (read once: HDF5's property lists
    cost about 50 us a dataset per look, and a write touches some forty datasets)."""

    rows: int  # rows per chunk (0: not chunked)
    dtype: np.dtype
    trailing: tuple  # the shape after the first (time) axis
    direct: bool  # shuffle + gzip on a float dataset: its chunks are compressed here


def chunk_layout(ds) -> ChunkLayout:
    """The ChunkLayout of an h5py dataset."""
    rows = ds.chunks[0] if ds.chunks else 0
    direct = bool(rows) and set(ds._filters) == {"shuffle", "gzip"} and ds.dtype.kind == "f"
    return ChunkLayout(rows, ds.dtype, tuple(ds.shape[1:]), direct)


def created_layout(rows: int, dtype, trailing: tuple = ()) -> ChunkLayout:
    """The ChunkLayout of a dataset the writer creates with `rows` per chunk, `dtype`
    and COMPRESSION, known without asking HDF5 (its property lists cost about 0.1 ms a
    dataset, 4-5 ms of every run; tests/output/test_write_chunks.py checks the two
    agree for every dataset of a run file)."""
    dtype = np.dtype(dtype)
    direct = (bool(rows) and COMPRESSION["shuffle"] and COMPRESSION["compression"] == "gzip"
              and dtype.kind == "f")
    return ChunkLayout(rows, dtype, tuple(trailing), direct)


def write_chunks(ds, first: int, values: np.ndarray, layout: ChunkLayout | None = None) -> None:
    """ds[first:first + len(values)] = values, written as whole compressed chunks.

    The chunks are compressed here, as HDF5's filters would (shuffle, then deflate at
    COMPRESSION's level, a zlib stream any gzip filter reads), and written with
    H5Dwrite_chunk: libdeflate compresses about 3x faster than zlib at the same size and
    releases the GIL while it compresses, HDF5's own filters do not, so a write in the
    writer thread no longer stalls the run loop. Values are converted to the dataset's
    type first (float64 -> float32 rounds to nearest, as HDF5's conversion). Falls back
    to a plain write when `first` is not on a chunk boundary or the dataset is not
    filtered that way. `layout` is chunk_layout(ds), when the caller has it already."""
    layout = layout or chunk_layout(ds)
    chunk = layout.rows
    if not layout.direct or first % chunk:
        ds[first:first + len(values)] = values
        return
    level = COMPRESSION["compression_opts"]
    # a value beyond float32's range (a diverging run, before its state is non-finite
    # in float64) is stored as inf, as HDF5's conversion does, without numpy's warning
    with np.errstate(over="ignore"):
        data = np.ascontiguousarray(values, dtype=layout.dtype)
    itemsize = data.dtype.itemsize
    trailing = (0,) * (data.ndim - 1)
    for start in range(0, len(data), chunk):
        piece = data[start:start + chunk]
        if len(piece) < chunk:  # the last, partial chunk: HDF5 stores whole chunks
            full = np.zeros((chunk,) + data.shape[1:], dtype=data.dtype)
            full[:len(piece)] = piece
            piece = full
        # shuffle: byte k of every element together, then deflate
        shuffled = np.ascontiguousarray(
            piece.reshape(-1).view(np.uint8).reshape(-1, itemsize).T).tobytes()
        ds.id.write_direct_chunk((first + start,) + trailing,
                                  deflate.zlib_compress(shuffled, level))


def write_text_attributes(obj, values: dict[str, str]) -> None:
    """obj.attrs[name] = text for each item, as h5py writes a str (a scalar
    variable-length UTF-8 string), through HDF5's attribute calls directly: h5py's
    attrs[...] costs about 0.1 ms an attribute, and a run's layout has some 120 of
    them. For a new object only (an existing attribute of that name is not replaced);
    tests/output/test_write_chunks.py checks the types against h5py's."""
    vlen, file_type, memory_type, scalar = _text_attribute_types()
    for name, text in values.items():
        attribute = h5py.h5a.create(obj.id, name.encode(), file_type, scalar)
        attribute.write(np.array(text, dtype=vlen), mtype=memory_type)


@lru_cache(maxsize=1)
def _text_attribute_types():
    """(numpy dtype, file type, memory type, scalar dataspace) of a text attribute: HDF5
    objects of no file, made once."""
    vlen = h5py.string_dtype("utf-8")
    return (vlen, h5py.h5t.py_create(vlen, logical=True), h5py.h5t.py_create(vlen),
            h5py.h5s.create(h5py.h5s.SCALAR))


@dataclass
class RunWriter:
    """Writes the samples of a run to an HDF5 file in whole blocks, opening it only for
    each write; the samples of the block in progress wait in memory."""

    path: Path
    n_nodes: int
    motor: bool
    agitator: bool
    rows: int = 0  # output samples appended
    written: int = 0  # output samples in the file
    every: int = 1  # output samples per along-string sample
    precision: str = "float64"  # of the channels (PRECISIONS); time and depth stay float64
    pending: dict = field(default_factory=dict)  # dataset -> arrays not yet written
    # (output samples appended when it was taken, the solver state then) of the last
    # append, written to /state when the file's samples reach it
    pending_state: tuple | None = None
    identity: tuple[int, int] | None = None  # (device, inode) of the file it created
    # extra per-sample series (name, units, description, dtype), given at creation and
    # appended by name: a program's phase and set points, replayed recordings
    series: tuple = ()

    # left free on the disk after every write, for the closing attributes (the error,
    # the energy audit) and the metadata a write adds
    SPACE_RESERVE = 512 * 1024
    # writes (each a copy of the file, see _publish) at most once per this many wall
    # seconds, and their copying no more than this fraction of the wall time; a SIGKILL
    # loses at most the samples since the last write
    CHECKPOINT_SECONDS = 0.25
    CHECKPOINT_COST_FRACTION = 0.05
    PENDING_BYTES_MAX = 64 * 1024 * 1024  # samples in memory that force a write
    pending_bytes: int = 0
    # monotonic time of the last write; none yet: the first complete block goes to the
    # file at once (the file is then nearly empty, its copy free), in the writer thread
    # while the kernel computes the next, instead of waiting out CHECKPOINT_SECONDS
    last_write: float = -math.inf
    copy_cost: float = 0.0  # wall seconds the last write spent copying the file
    taken: int = 0  # output samples handed to a write (written, or in flight)
    failed: bool = False  # a write failed: the file ends at its last good write
    _io: object = None  # the writer thread (concurrent.futures executor), made on demand
    _inflight: object = None  # the write in flight (a Future)
    # dataset -> ChunkLayout, known from its creation (every copy of the file has them)
    _layouts: dict = field(default_factory=dict)
    # while the layout is made (_new_chunked): the first dataset's property lists and
    # type of each kind, the groups, the time scales by name
    _kinds: dict = field(default_factory=dict)
    _groups_made: dict = field(default_factory=dict)
    _scales: dict = field(default_factory=dict)

    @classmethod
    def create(cls, path: Path, md_nodes: np.ndarray, config_yaml: str, resolved: dict,
               settings: dict, motor: bool, agitator: bool, every: int = 1,
               precision: str = "float64", series: tuple = ()) -> RunWriter:
        # the layout is written under a temporary name and renamed into place when it is
        # complete: a process killed meanwhile leaves no half-made file at `path`
        path = Path(path)
        # created exclusively (O_EXCL | O_NOFOLLOW) under a random name
        part = output_guard.create_exclusive(path.parent, f".{path.name}.", ".part")
        writer = cls(part, len(md_nodes), motor, agitator, every=every, precision=precision,
                     series=tuple(series))
        try:
            writer._create_layout(md_nodes, config_yaml, resolved, settings)
            writer.identity = output_guard.identity_of(part)  # a rename keeps it
            os.replace(part, path)
        finally:
            part.unlink(missing_ok=True)
        writer.path = path
        return writer

    @property
    def block(self) -> int:
        """Output samples per written block (the HDF5 chunk of a time series)."""
        return block_rows(self.every, self.n_nodes)[0]

    @property
    def string_chunk(self) -> int:
        """Along-string samples per block (the HDF5 chunk of an along-string history)."""
        return block_rows(self.every, self.n_nodes)[1]

    def _groups(self) -> tuple[str, ...]:
        """The groups of full-rate time series."""
        extra = tuple(dict.fromkeys(name.split("/")[0] for name, *_ in self.series))
        return FULL_RATE_GROUPS + (("motor",) if self.motor else ()) + (
            ("agitator",) if self.agitator else ()) + extra

    def _channel_dtype(self, name: str) -> str:
        return "f8" if name in FLOAT64_ALWAYS else PRECISIONS[self.precision]

    def _new_chunked(self, f, name: str, rows: int, dtype, trailing: tuple = ()):
        """An empty chunked dataset `name` of `rows` per chunk (extendable along its
        first axis; `trailing` the other axes), COMPRESSION'ed, its ChunkLayout kept. The
        first of each kind (chunk shape and type) is made by h5py; the others with
        HDF5's calls and that one's property lists and type (h5py's create_dataset costs
        about 0.25 ms, a run's layout has some forty; tests/output/test_write_chunks.py
        checks the property lists)."""
        kind = (rows, trailing, np.dtype(dtype).str)
        made = self._kinds.get(kind)
        if made is None:
            ds = f.create_dataset(name, shape=(0,) + trailing, maxshape=(None,) + trailing,
                                  chunks=(rows,) + trailing, dtype=dtype, **COMPRESSION)
            self._kinds[kind] = (ds.id.get_create_plist(), ds.id.get_type())
        else:
            dcpl, type_id = made
            parent, _, base = name.rpartition("/")
            group = self._groups_made.get(parent)
            if group is None:
                group = self._groups_made[parent] = f.require_group(parent) if parent else f
            space = h5py.h5s.create_simple((0,) + trailing,
                                           (h5py.h5s.UNLIMITED,) + trailing)
            ds = h5py.Dataset(h5py.h5d.create(group.id, base.encode(), type_id, space,
                                              dcpl=dcpl))
        self._layouts[name] = created_layout(rows, dtype, trailing)
        return ds

    def _create_layout(self, md_nodes, config_yaml, resolved, settings) -> None:
        # what _new_chunked made first of each kind, the groups, the time scales
        self._kinds, self._groups_made, self._scales = {}, {}, {}
        f = h5py.File(self.path, "w")
        f.attrs["drillsim_version"] = __version__
        f.attrs["config_yaml"] = config_yaml
        f.attrs["resolved_parameters"] = json.dumps(resolved)
        f.attrs["created"] = datetime.now(timezone.utc).isoformat()
        f.attrs["complete"] = False
        f.attrs["integrator"] = json.dumps(settings)
        f.attrs["references"] = json.dumps(resolved.get("references", {}))
        f.attrs["Conventions"] = "CF-1.10"
        chunk = self.block
        # /time: the h5py readers' time axis; in netCDF terms a bare root dimension
        time = self._create_time(f, "time", chunk, "simulated time of every sample")
        time.make_scale(NETCDF_DIMENSION_ONLY)
        for group in self._groups():
            self._create_time(f, f"{group}/time", chunk,
                              "simulated time of every sample").make_scale("time")
        string_time = self._create_time(
            f, "string/time", self.string_chunk,
            "simulated time of the along-string samples (every "
            f"{self.every} output sample{'s' if self.every > 1 else ''})")
        string_time.make_scale("time")
        md = f["string"].create_dataset("md", data=np.asarray(md_nodes, dtype="f8"))
        self._describe(md, "m", "measured depth of each node (bottom of its segment)")
        md.make_scale("md")
        for name, _, units, desc in self._scalar_channels() + ENERGY_CHANNELS:
            self._create(f, name, units, desc)
        self._create(f, _DEPTH.dataset, _DEPTH.unit, _DEPTH.description)
        n = self.n_nodes
        for name, _, units, desc in NODE_CHANNELS:
            # along-string histories in float32 (7 digits), whatever the precision
            ds = self._new_chunked(f, name, self.string_chunk, node_dtype(name), (n,))
            self._describe(ds, units, desc)
            ds.dims[0].attach_scale(string_time)
            ds.dims[1].attach_scale(md)
        for name, units, desc, dtype in self.series:
            self._create(f, name, units, desc, dtype=dtype)
        f.close()
        self._kinds, self._groups_made, self._scales = {}, {}, {}

    @staticmethod
    def _describe(ds, units: str, description: str) -> None:
        write_text_attributes(ds, {"units": units, "description": description,
                                   # the CF name of the attribute
                                   "long_name": description})

    def _create_time(self, f, name: str, chunk: int, description: str):
        ds = self._new_chunked(f, name, chunk, "f8")
        self._scales[name] = ds
        self._describe(ds, "s", description)
        return ds

    def _scalar_channels(self):
        channels = list(SCALAR_CHANNELS)
        if self.motor:
            channels += MOTOR_CHANNELS
        if self.agitator:
            channels += AGITATOR_CHANNELS
        return channels

    def _create(self, f, name, units, desc, dtype=None):
        """A full-rate time series, attached to the `time` scale of its group."""
        dtype = dtype or self._channel_dtype(name)
        ds = self._new_chunked(f, name, self.block, dtype)
        self._describe(ds, units, desc)
        ds.dims[0].attach_scale(self._scales[f"{name.split('/')[0]}/time"])

    def string_rows(self, rows: int) -> int:
        """Along-string samples among the first `rows` output samples: those whose index
        is a multiple of `every` (the first sample, t = 0, is one)."""
        return -(-rows // self.every)

    def append(self, time: np.ndarray, out: np.ndarray, onode: np.ndarray,
               energy: np.ndarray, mech: np.ndarray, bit_depth: np.ndarray,
               state: dict | None = None, series: dict | None = None) -> None:
        """Take a chunk of samples; write every block it completes. `state`
        (drillsim.continuation.write_state's arguments: carried, ident, references) is the
        solver state at the chunk's last sample: it rewrites the /state group when the
        file's samples reach that sample (the run loop ends its chunks on block
        boundaries, so every block written carries its state), so the file can be
        continued from its last sample. `series` holds the values of the writer's extra
        series at these samples."""
        m = len(time)
        if m == 0:
            return
        self._reap(wait=False)  # the error of the last write, if it failed
        start = self.rows
        values = {"time": time}
        for group in self._groups():
            values[f"{group}/time"] = time
        for name, ch, _, _ in self._scalar_channels():
            values[name] = out[ch, :m]
        values[_DEPTH.dataset] = bit_depth[:m]
        for name, ch, _, _ in ENERGY_CHANNELS:
            values[name] = mech[:m] if ch is None else energy[:m, ch]
        # the along-string samples of this chunk: global indices that are multiples of
        # `every`, the first at local index (-start) mod every
        along = slice((-start) % self.every, m, self.every)
        values["string/time"] = time[along]
        for name, ch, _, _ in NODE_CHANNELS:
            values[name] = onode[ch, :m, :][along]
        for name, *_ in self.series:
            values[name] = series[name][:m]
        for name, value in values.items():
            # a copy: the solver reuses its buffers for the next chunk
            self.pending.setdefault(name, []).append(np.array(value))
        self.rows = start + m
        # after a failed chunk no state: the file's /state stays at its last good sample
        self.pending_state = (self.rows, state) if state is not None else None
        self.pending_bytes += sum(np.asarray(v).nbytes for v in values.values())
        if self._due():
            if self._inflight is not None:
                if self.pending_bytes < self.PENDING_BYTES_MAX:
                    return  # the last write is still going: the next append asks again
                self._reap(wait=True)
            self._submit((self.rows // self.block) * self.block)

    def _due(self) -> bool:
        """Whether the samples in memory should go to the file now: every write copies the
        whole file, so writes are spaced by wall time (at least CHECKPOINT_SECONDS, and
        at least 1/CHECKPOINT_COST_FRACTION times the last write's copying) and come
        sooner only when the samples in memory pass PENDING_BYTES_MAX."""
        if self.pending_bytes >= self.PENDING_BYTES_MAX:
            return True
        if self.rows % self.block:  # between block boundaries: the /state would lag
            return False
        spacing = max(self.CHECKPOINT_SECONDS, self.copy_cost / self.CHECKPOINT_COST_FRACTION)
        return _time.monotonic() - self.last_write >= spacing

    def _write(self, upto: int, attrs: dict | None = None, measured=None) -> None:
        """Write the pending samples up to output sample `upto` (a block boundary, or the
        end of the run) and `attrs` now, in this thread; keep the rest in memory.
        `measured`: None, or a callable returning more attributes, called once the
        samples are written (the run's wall time, its writing included)."""
        try:
            job = self._take(upto, attrs)
            job["measured"] = measured
            self._publish(job)
        except BaseException:
            self.failed = True  # as for a write in flight (_reap)
            raise

    def _submit(self, upto: int) -> None:
        """Hand the pending samples up to `upto` to the writer thread: the file work
        (compression, the copy, the rename) then overlaps the next chunk's computation,
        which runs without the GIL. One write is in flight at a time; its error is
        raised by the next append or by finish."""
        from concurrent.futures import ThreadPoolExecutor

        job = self._take(upto, None)
        if self._io is None:
            self._io = ThreadPoolExecutor(1, thread_name_prefix="drillsim-writer")
        self._inflight = self._io.submit(self._publish, job)

    def _reap(self, wait: bool) -> None:
        """Collect the write in flight (waiting for it if `wait`); raise its error."""
        if self._inflight is None or not (wait or self._inflight.done()):
            return
        future, self._inflight = self._inflight, None
        try:
            future.result()
        except BaseException:
            self.failed = True  # what it held is lost: later writes would leave a gap
            raise

    def _take(self, upto: int, attrs: dict | None) -> dict:
        """Move the samples from the last taken one to `upto` (and the solver state at
        `upto`, and `attrs`) out of memory into a write job."""
        start = self.taken
        upto = max(upto, start)
        s_start, s_end = self.string_rows(start), self.string_rows(upto)
        data = {}
        for name, parts in self.pending.items():
            values = np.concatenate(parts) if len(parts) > 1 else parts[0]
            first, last = (s_start, s_end) if name.startswith("string/") else (start, upto)
            data[name] = values[:last - first]
            self.pending[name] = [values[last - first:]]
        self.pending_bytes = sum(part.nbytes for parts in self.pending.values()
                                 for part in parts)
        state = None
        if self.pending_state is not None and self.pending_state[0] == upto:
            state, self.pending_state = self.pending_state[1], None
        self.taken = upto
        return {"start": start, "upto": upto, "data": data, "state": state, "attrs": attrs}

    def _head(self, job: dict, upto: int) -> dict:
        """The part of `job` up to output sample `upto` (no state, no attributes)."""
        s_start, s_end = self.string_rows(job["start"]), self.string_rows(upto)
        data = {name: values[:(s_end - s_start) if name.startswith("string/")
                             else (upto - job["start"])]
                for name, values in job["data"].items()}
        return {"start": job["start"], "upto": upto, "data": data, "state": None,
                "attrs": None}

    def _publish(self, job: dict) -> None:
        """Write a job to the file. The file is never modified in place:
        output_guard.rewrite_atomically appends to a copy and renames it over the file,
        so a kill at any moment leaves the file before or after this write."""
        start, upto = job["start"], job["upto"]
        if (upto <= start and job["attrs"] is None and job["state"] is None
                and job.get("measured") is None):
            return
        fits = self._fitting(start, upto)
        if fits < upto:  # a nearly full disk: the blocks that fit, then the error
            if fits > start:
                self._publish(self._head(job, fits))
            self._check_space(self.written, upto)
        s_start, s_end = self.string_rows(start), self.string_rows(upto)

        def edit(f) -> None:
            for name, values in job["data"].items():
                first, last = (s_start, s_end) if name.startswith("string/") else (start, upto)
                if last > first:
                    # the low-level open and the kept layout: f[name] and the property
                    # lists cost about a third of a short run's last write
                    ds = h5py.Dataset(h5py.h5d.open(f.id, name.encode()))
                    layout = self._layouts.get(name)
                    if layout is None:
                        layout = self._layouts[name] = chunk_layout(ds)
                    ds.id.set_extent((last,) + layout.trailing)
                    write_chunks(ds, first, values, layout)
            if job["state"] is not None:
                # the solver state at the file's last sample (drillsim.continuation)
                from drillsim.continuation import write_state

                write_state(f, **job["state"])
            attrs = job["attrs"] or {}
            if job.get("measured") is not None:
                attrs = dict(attrs, **job["measured"]())
            for key, value in attrs.items():
                f.attrs[key] = value if not isinstance(value, (dict, list)) else json.dumps(value)

        self.identity, self.copy_cost = output_guard.rewrite_atomically(
            self.path, self.identity, edit)
        self.written = upto
        self.last_write = _time.monotonic()

    def _check_space(self, start: int, end: int) -> None:
        """Raise OSError(ENOSPC) before an append that would not fit on the disk: HDF5
        does not report a failed chunk write until the file is closed (and then only as
        ignored exceptions), so a full disk would leave a broken file. Checked first, the
        file stays as the last write left it, readable."""
        need, free = self._space(start, end)
        if free < need:
            raise OSError(errno.ENOSPC,
                          f"No space left on device: {free / 1e6:.2f} MB free in "
                          f"{self.path.parent}, the next {end - start} samples and the copy "
                          f"of the file each write makes need {need / 1e6:.2f} MB",
                          str(self.path))

    def _fitting(self, start: int, end: int) -> int:
        """The last block boundary between `start` and `end` up to which the samples fit
        on the disk (`end` itself when all fit; `start` when not one block does)."""
        need, free = self._space(start, end)
        if need <= free:
            return end
        upto = (end // self.block) * self.block
        while upto > start and self._space(start, upto)[0] > free:
            upto -= self.block
        return max(upto, start)

    def _space(self, start: int, end: int) -> tuple[int, int]:
        """(bytes the samples start..end need at most, bytes free) in the output folder."""
        folder = self.path.parent
        if not folder.is_dir():
            raise FileNotFoundError(errno.ENOENT, "the output folder no longer exists",
                                    str(folder))
        if not self.path.is_file():
            raise FileNotFoundError(errno.ENOENT, "the output file was deleted during the run",
                                    str(self.path))
        # bounded by the raw bytes of the samples (compressed, they take less)
        scalar_bytes = 8 * (len(self._scalar_channels()) + len(ENERGY_CHANNELS) + 2
                            + len(self._groups()) + len(self.series))  # + time, depth and the group times
        string_row = 8 + self.n_nodes * sum(
            np.dtype(node_dtype(name)).itemsize for name, *_ in NODE_CHANNELS)
        string_new = self.string_rows(end) - self.string_rows(start)
        # + the copy of the file each write makes (output_guard.rewrite_atomically)
        need = ((end - start) * scalar_bytes + string_new * string_row + self.SPACE_RESERVE
                + self.path.stat().st_size)
        return need, shutil.disk_usage(folder).free

    def finish(self, complete: bool, attrs: dict, measured=None) -> None:
        """Wait for the write in flight, then write the samples still in memory with the
        closing attributes in one atomic rewrite; `measured` (None, or a callable
        returning more attributes, the run's wall time) is called once the samples are
        written, so what it measures includes their writing. When the disk cannot take
        those samples (nor a copy of the file), or a write in flight failed, the
        attributes are written in place all the same, with complete = false: the file
        ends at its last write; that error is raised after."""
        closing = dict(attrs, complete=bool(complete))
        error = None
        try:
            self._reap(wait=True)
        except OSError as exc:
            error = exc
        finally:
            if self._io is not None:
                self._io.shutdown(wait=True)
                self._io = None
        if error is None and not self.failed:
            try:
                self._write(self.rows, closing, measured)
                return
            except OSError as exc:
                if exc.errno != errno.ENOSPC:
                    raise
                error = exc  # the blocks that fitted are written (_publish)
        if error is not None:
            closing.update(complete=False, error=closing.get("error") or f"I/O error: {error}")
        if measured is not None:
            closing.update(measured())
        with output_guard.open_own(self.path, self.identity) as f:
            for key, value in closing.items():
                f.attrs[key] = value if not isinstance(value, (dict, list)) else json.dumps(value)
        if error is not None:
            raise error
