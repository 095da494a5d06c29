"""Refactors change no result: every golden case re-runs to identical datasets.

The comparison is exact (bit for bit, NaN equal to NaN), because the stick-slip
dynamics amplify any rounding difference and a restructuring that keeps the
arithmetic keeps every bit. A failure names the dataset and the largest difference.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.golden.cases import CASES, GOLDEN, NEEDS_SHARED, datasets, run_portable
from tests.shared_data import shared_fielddata_available, shared_fielddata_or_skip


@pytest.fixture(scope="module")
def portable_runs(tmp_path_factory):
    """Every case run once, in one subprocess compiled for the generic x86-64 CPU."""
    out_dir = tmp_path_factory.mktemp("golden")
    names = [name for name in sorted(CASES)
             if name not in NEEDS_SHARED or shared_fielddata_available()]
    done = run_portable(names, out_dir)
    return out_dir, done


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_output_is_unchanged(name, portable_runs):
    if name in NEEDS_SHARED:
        shared_fielddata_or_skip()
    reference = GOLDEN / f"{name}.h5"
    assert reference.exists(), f"no golden file {reference}: run scripts/make_golden.py {name}"
    out_dir, done = portable_runs
    run_file = out_dir / f"{name}.h5"
    assert run_file.exists(), f"{name} did not run:\n{done.stdout}\n{done.stderr[-3000:]}"
    assert f"{name}: " in done.stdout and "complete=True" in done.stdout.split(f"{name}: ")[1]
    expected = datasets(reference)
    got = datasets(run_file)
    # every golden dataset must still be written; a dataset that a later version adds
    # (a new output channel) changes no existing result and is not compared
    missing = sorted(set(expected) - set(got))
    assert not missing, f"{name}: datasets no longer written: {missing}"
    for key, want in expected.items():
        have = got[key]
        assert have.shape == want.shape, f"{name}:{key} shape {have.shape} != {want.shape}"
        if np.array_equal(have, want, equal_nan=have.dtype.kind == "f"):
            continue
        diff = np.nanmax(np.abs(have.astype(float) - want.astype(float)))
        pytest.fail(f"{name}:{key} differs from the golden output (max |diff| {diff:.3e})")
