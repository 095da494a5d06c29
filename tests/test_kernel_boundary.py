"""The numba kernels stay plain: no module of drillsim/kernels imports pydantic, h5py,
typer, yaml or drillsim.config (drillsim/kernels/__init__.py; STYLE.md item 1).

Two checks:
- each module imported alone in a fresh interpreter: none of the forbidden packages is in
  sys.modules afterwards (yaml excepted: numba itself imports PyYAML when it is
  installed, to read .numba_config.yaml);
- all the modules imported in one fresh interpreter with an import hook that refuses the
  forbidden packages and records who asked: nothing but numba asks for any of them
  (this also covers yaml, which numba would otherwise have loaded first).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
KERNELS = ROOT / "drillsim" / "kernels"
MODULES = ["drillsim.kernels"] + sorted(
    f"drillsim.kernels.{p.stem}" for p in KERNELS.glob("*.py") if p.stem != "__init__")
FORBIDDEN = ["pydantic", "h5py", "typer", "yaml", "drillsim.config"]

_PLAIN = """
import importlib, json, sys
importlib.import_module(sys.argv[1])
forbidden = json.loads(sys.argv[2])
hits = sorted(m for m in sys.modules
              if any(m == f or m.startswith(f + ".") for f in forbidden))
print(json.dumps(hits))
"""

_HOOKED = """
import importlib, json, sys
forbidden = json.loads(sys.argv[2])
asked = []

class Refuse:
    def find_spec(self, name, path=None, target=None):
        if any(name == f or name.startswith(f + ".") for f in forbidden):
            frame = sys._getframe(1)
            while frame is not None and (frame.f_code.co_filename.startswith("<frozen")
                                         or "importlib" in frame.f_code.co_filename):
                frame = frame.f_back
            asker = frame.f_globals.get("__name__", "?") if frame is not None else "?"
            asked.append([name, asker])
            raise ModuleNotFoundError(f"{name} is refused by the kernel-boundary test")
        return None

sys.meta_path.insert(0, Refuse())
errors = {}
for module in sys.argv[1].split(","):
    try:
        importlib.import_module(module)
    except Exception as exc:
        errors[module] = f"{type(exc).__name__}: {exc}"
print(json.dumps({"asked": asked, "errors": errors}))
"""


def _python(script: str, module: str):
    proc = subprocess.run([sys.executable, "-c", script, module, json.dumps(FORBIDDEN)],
                          capture_output=True, text=True, timeout=120, cwd=ROOT,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_the_kernel_modules_are_found():
    assert "drillsim.kernels.step" in MODULES
    assert len(MODULES) >= 5


@pytest.mark.parametrize("module", MODULES)
def test_no_forbidden_module_after_import(module):
    hits = _python(_PLAIN, module)
    hits = [m for m in hits if m.split(".")[0] != "yaml"]  # numba's own optional import
    assert hits == [], f"importing {module} loaded {hits}"


def test_nothing_in_drillsim_asks_for_a_forbidden_module():
    report = _python(_HOOKED, ",".join(MODULES))
    assert report["errors"] == {}, f"modules that need a forbidden module: {report}"
    ours = [(name, asker) for name, asker in report["asked"]
            if asker == "?" or asker.split(".")[0] not in ("numba", "llvmlite")]
    assert ours == [], f"forbidden imports requested by {ours}"


def test_the_hook_catches_an_offender():
    """The check above can fail: drillsim.config.loader asks for drillsim.config."""
    report = _python(_HOOKED, "drillsim.config.loader")
    assert "drillsim.config.loader" in report["errors"]
    assert any(name.startswith("drillsim.config") for name, _ in report["asked"])
