"""Shared well plans and helpers for the config tests."""

from __future__ import annotations

import pytest

from drillsim.config.loader import load_plan_text
from drillsim.errors import ConfigError

# The horizontal sample well of the brief: vertical to 1100 m, 10 deg/30 m build to 90 deg,
# 1500 m lateral. One line per item so that each line number is easy to find.
SAMPLE = """\
name: test
trajectory:
  survey: {md: [0, 1100, 1370, 2870], inclination: [0, 0, 90, 90], azimuth: [0, 0, 0, 0]}
wellbore:
  - {type: cased, bottom_md: 1100, inner_diameter: 0.2245}
  - {type: open, bottom_md: 2870, diameter: 0.2223}
string:
  - {type: drill_pipe, length: 2565, od: 0.1143, id: 0.09718, linear_mass: 27.4, tool_joint_od: 0.1588}
  - {type: hwdp, length: 250, od: 0.1143, id: 0.0714, linear_mass: 62.5}
  - {type: collar, length: 30, od: 0.1715, id: 0.0714}
  - {type: bit, diameter: 0.2223}
operation: {mode: rotating_off_bottom}
"""


class Plans:
    """Helpers: edit the sample, load text, collect problems, find lines."""

    sample = SAMPLE

    @staticmethod
    def edit(text: str, old: str, new: str) -> str:
        assert old in text, f"test bug: {old!r} not in the plan"
        return text.replace(old, new, 1)

    @staticmethod
    def line(text: str, needle: str) -> int:
        """1-based line of the first line containing `needle`."""
        for number, line in enumerate(text.splitlines(), start=1):
            if needle in line:
                return number
        raise AssertionError(f"test bug: {needle!r} not in the plan")

    @staticmethod
    def problems(text: str, base_dir=None, overrides=()) -> list:
        with pytest.raises(ConfigError) as info:
            load_plan_text(text, base_dir=base_dir, overrides=overrides)
        assert info.value.exit_code == 2
        return info.value.problems

    @classmethod
    def problem(cls, text: str, path: str, base_dir=None, overrides=()):
        """The one problem at `path` (fails if there is none or several)."""
        every = cls.problems(text, base_dir, overrides)
        found = [p for p in every if p.path == path]
        assert len(found) == 1, f"expected one problem at {path}, got: {[str(p) for p in every]}"
        return found[0]


@pytest.fixture
def plans() -> type[Plans]:
    return Plans
