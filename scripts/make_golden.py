"""Write the golden outputs of tests/golden/cases.py (tests/golden/<case>.h5).

    python scripts/make_golden.py            # every case
    python scripts/make_golden.py hw_pi ...  # some

Run it only for a deliberate physics change, in a commit of its own with a CHANGELOG line.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import tempfile  # noqa: E402

import h5py  # noqa: E402

from tests.golden.cases import CASES, GOLDEN, datasets, run_case  # noqa: E402


def main(names: list[str]) -> None:
    for name in names or list(CASES):
        with tempfile.TemporaryDirectory() as tmp:
            result = run_case(name, Path(tmp) / "run.h5")
            found = datasets(Path(tmp) / "run.h5")
        # the datasets only, compact (the run's own chunking is sized for long runs)
        with h5py.File(GOLDEN / f"{name}.h5", "w") as golden:
            for key, values in found.items():
                golden.create_dataset(key, data=values, compression="gzip", shuffle=True)
        print(f"{name}: {result.simulated_time:.2f} s, complete={result.complete}")


if __name__ == "__main__":
    main(sys.argv[1:])
