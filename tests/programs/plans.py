"""Plans for the program tests: a shipped well with its operation block replaced."""

from __future__ import annotations

from pathlib import Path

from drillsim.config.loader import load_plan_text
from tests.golden.cases import datasets  # noqa: F401 - the programs tests compare files

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs"


def with_operation(config: str, operation: str, simulation: str = "", extra: str = "") -> str:
    """The text of configs/`config` with its `operation:` and `simulation:` blocks
    replaced by the given YAML (each a block starting with its key); `extra` top-level
    keys are added."""
    text = (CONFIGS / config).read_text()
    head = text[:text.index("operation:")]
    return head + extra + operation.strip() + "\n" + (simulation.strip() + "\n" if simulation
                                                      else "")


def load(text: str, base_dir: Path | None = None, overrides=()):
    return load_plan_text(text, base_dir or ROOT, "plan.yaml", list(overrides))
