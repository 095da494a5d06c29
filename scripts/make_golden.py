"""Write the golden outputs of tests/golden/cases.py (tests/golden/<case>.h5).

    python scripts/make_golden.py            # every case
    python scripts/make_golden.py hw_pi ...  # some
    python scripts/make_golden.py --out DIR  # into DIR instead (what test_golden does)

It re-runs itself with tests/golden/cases.PORTABLE_ENV (kernels compiled for the
generic x86-64 CPU), so the files are the same whichever machine writes them.

Run it only for a deliberate physics change, in a commit of its own with a CHANGELOG line.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import argparse  # noqa: E402
import os  # noqa: E402
import tempfile  # noqa: E402

import h5py  # noqa: E402

from tests.golden.cases import CASES, GOLDEN, datasets, run_case, run_portable  # noqa: E402


def warm(names: list[str]) -> None:
    """Run each case for 0.2 s: compiles and caches every kernel the cases use."""
    import tests.golden.cases as cases

    with tempfile.TemporaryDirectory() as tmp:
        for name in names or list(CASES):
            plan, overrides, _ = CASES[name]
            cases.CASES[name] = (plan, overrides, 0.2)
            try:
                run_case(name, Path(tmp) / "warm.h5")
            except Exception as error:  # the real run reports it
                print(f"{name}: warm-up failed: {error}", file=sys.stderr)


def main(names: list[str], out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in names or list(CASES):
        with tempfile.TemporaryDirectory() as tmp:
            try:
                result = run_case(name, Path(tmp) / "run.h5")
            except Exception as error:  # one case's failure must not hide the others
                print(f"{name}: FAILED {type(error).__name__}: {error}", file=sys.stderr)
                continue
            found = datasets(Path(tmp) / "run.h5")
        # the datasets only, compact (the run's own chunking is sized for long runs)
        with h5py.File(out_dir / f"{name}.h5", "w") as golden:
            for key, values in found.items():
                golden.create_dataset(key, data=values, compression="gzip", shuffle=True)
        print(f"{name}: {result.simulated_time:.2f} s, complete={result.complete}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="cases (default: all)")
    parser.add_argument("--out", type=Path, default=GOLDEN, help="directory to write into")
    parser.add_argument("--warm", action="store_true", help="only fill the kernel cache")
    args = parser.parse_args()
    if os.environ.get("DRILLSIM_GOLDEN_PORTABLE") != "1":
        done = run_portable(args.names, args.out)
        sys.stdout.write(done.stdout)
        sys.stderr.write(done.stderr)
        sys.exit(done.returncode)
    if args.warm:
        warm(args.names)
    else:
        main(args.names, args.out)
