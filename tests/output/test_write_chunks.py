"""The writer's own chunk compression (drillsim.output.write_chunks): chunks compressed by
libdeflate and written directly must read back bit for bit through HDF5's standard gzip
filter, in float64 and float32, 1-D and 2-D, with a partial last chunk and when the
write does not start on a chunk boundary; and the files must be as compact as HDF5's
own deflate (zlib) makes them at the level their filter metadata names.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from drillsim.output import COMPRESSION, write_chunks


def _signal(shape, dtype, seed=0):
    """A smooth signal with noise: like a run's channels, compressible but not trivially."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 20.0, shape[0])
    base = np.sin(2 * np.pi * 1.3 * t) * 1e4 + 3e5
    values = base.reshape((-1,) + (1,) * (len(shape) - 1)) + rng.normal(0, 50, shape)
    return values.astype(dtype)


@pytest.mark.parametrize("shape, chunk, dtype", [
    ((5000,), (1024,), "f8"),
    ((700, 97), (102, 97), "f4"),
    ((1024,), (1024,), "f8"),  # exactly one chunk
    ((10,), (1024,), "f8"),  # less than one chunk
])
def test_direct_chunks_read_back_bit_for_bit(tmp_path, shape, chunk, dtype):
    values = _signal(shape, "f8")
    with h5py.File(tmp_path / "c.h5", "w") as f:
        ds = f.create_dataset("x", shape=shape, dtype=dtype, chunks=chunk,
                              maxshape=(None,) + shape[1:], **COMPRESSION)
        write_chunks(ds, 0, values)
    with h5py.File(tmp_path / "c.h5", "r") as f:
        got = f["x"][...]
        assert f["x"].compression == "gzip" and f["x"].shuffle
    # float64 -> float32 rounds to nearest, as HDF5's own conversion does
    np.testing.assert_array_equal(got, values.astype(dtype))


def test_a_write_off_a_chunk_boundary_falls_back_and_still_reads_back(tmp_path):
    values = _signal((3000,), "f8", seed=1)
    with h5py.File(tmp_path / "c.h5", "w") as f:
        ds = f.create_dataset("x", shape=(3000,), dtype="f8", chunks=(1024,), **COMPRESSION)
        write_chunks(ds, 0, values[:1024])
        write_chunks(ds, 1024, values[1024:1500])  # a partial chunk ...
        write_chunks(ds, 1500, values[1500:])  # ... then a start inside a chunk
    with h5py.File(tmp_path / "c.h5", "r") as f:
        np.testing.assert_array_equal(f["x"][...], values)


def test_files_are_as_compact_as_hdf5s_own_deflate(tmp_path):
    """libdeflate at the metadata's level against HDF5's zlib at the same level: within
    3 % (measured 0.2 % on a 600 s run's channels; libdeflate level 1 searches longer
    matches than zlib's level 1). An uncompressed write would be about 1.8x larger."""
    values = _signal((20 * 1024,), "f8", seed=2)
    with h5py.File(tmp_path / "ours.h5", "w") as f:
        ds = f.create_dataset("x", shape=values.shape, dtype="f8", chunks=(1024,),
                              **COMPRESSION)
        write_chunks(ds, 0, values)
        ours = ds.id.get_storage_size()
    with h5py.File(tmp_path / "hdf5.h5", "w") as f:
        ds = f.create_dataset("x", data=values, chunks=(1024,), **COMPRESSION)
        theirs = ds.id.get_storage_size()
    assert ours <= 1.03 * theirs, (ours, theirs)
    assert ours < 0.9 * values.nbytes, (ours, values.nbytes)


@pytest.mark.parametrize("precision, every", [("float64", 1), ("float32", 7)])
def test_the_layouts_the_writer_knows_are_the_files(tmp_path, precision, every):
    """RunWriter keeps each dataset's ChunkLayout from its creation instead of asking
    HDF5 at the first write: for every chunked dataset of a run file (motor, agitator and
    extra series included) it must be what the file says."""
    from drillsim.output import RunWriter, chunk_layout

    series = (("operation/phase", "1", "phase number", "i1"),
              ("operation/surface_rpm", "rpm", "set point", "f8"))
    writer = RunWriter.create(tmp_path / "r.h5", np.linspace(10.0, 970.0, 97), "{}", {}, {},
                              motor=True, agitator=True, every=every, precision=precision,
                              series=series)
    with h5py.File(tmp_path / "r.h5", "r") as f:
        chunked = []
        f.visititems(lambda name, obj: chunked.append(name)
                     if isinstance(obj, h5py.Dataset) and obj.chunks else None)
        assert len(chunked) > 40 and sorted(chunked) == sorted(writer._layouts)
        for name in chunked:
            assert writer._layouts[name] == chunk_layout(f[name]), name
        # the datasets made with HDF5's calls (all but the first of each kind) are what
        # h5py's create_dataset makes: property lists, type, shape and maximum shape
        # (both files read back: HDF5 reports some properties of a reopened dataset
        # differently from a new one's)
        with h5py.File(tmp_path / "reference.h5", "w") as g:
            for name in chunked:
                ds = f[name]
                g.create_dataset(name, shape=ds.shape, maxshape=ds.maxshape,
                                 chunks=ds.chunks, dtype=ds.dtype, **COMPRESSION)
        with h5py.File(tmp_path / "reference.h5", "r") as g:
            for name in chunked:
                ds, ref = f[name], g[name]
                assert ds.id.get_create_plist().equal(ref.id.get_create_plist()), name
                assert ds.id.get_type() == ref.id.get_type(), name
                assert (ds.shape, ds.maxshape) == (ref.shape, ref.maxshape), name
                assert ds.compression == "gzip" and ds.shuffle, name
                # no timestamps, as h5py makes them (a file's bytes not its date's)
                assert h5py.h5o.get_info(ds.id).mtime == 0, name


def test_text_attributes_are_as_h5py_writes_a_str(tmp_path):
    """write_text_attributes (the layout's units and descriptions, HDF5's calls directly)
    gives what h5py's attrs[name] = str gives: a scalar variable-length UTF-8 string of
    the same value, read back as str."""
    from drillsim.output import write_text_attributes

    values = {"units": "m/s", "description": "velocity of the node, +down (é, µ)",
              "long_name": ""}
    with h5py.File(tmp_path / "a.h5", "w") as f:
        mine = f.create_dataset("mine", shape=(3,), dtype="f8")
        theirs = f.create_dataset("theirs", shape=(3,), dtype="f8")
        write_text_attributes(mine, values)
        for name, text in values.items():
            theirs.attrs[name] = text
    with h5py.File(tmp_path / "a.h5", "r") as f:
        for name, text in values.items():
            assert f["mine"].attrs[name] == text and isinstance(f["mine"].attrs[name], str)
            a = h5py.h5a.open(f["mine"].id, name.encode())
            b = h5py.h5a.open(f["theirs"].id, name.encode())
            assert a.get_type() == b.get_type()  # H5Tequal
            ta, tb = a.get_type(), b.get_type()
            assert (ta.is_variable_str(), ta.get_cset()) == (tb.is_variable_str(),
                                                             tb.get_cset()) == (True, 1)
            assert (a.get_space().get_simple_extent_type()
                    == b.get_space().get_simple_extent_type() == h5py.h5s.SCALAR)
