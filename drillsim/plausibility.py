"""Inputs that are valid but physically absurd: warned about, not refused.

A plan may pass every bound and still describe no real well: mud denser than the
string's steel (the string floats: its buoyed weight is negative), or a string whose
static hookload is negative (the rig would have to push it into the hole). drillsim
computes such cases faithfully, but a user who typed "9.6 sg" for "9.6 ppg" should hear
about it. Each finding is a PhysicallyAbsurdWarning (warnings.warn: the CLI shows it on
stderr) and a line of the `warnings` list that `drillsim validate --json` returns.
"""

from __future__ import annotations

import warnings

import numpy as np


class PhysicallyAbsurdWarning(UserWarning):
    """A valid input that no real well has (mud denser than steel, negative hookload)."""


def absurd_inputs(bundle, static_hookload: float | None = None) -> list[str]:
    """The findings for a segment bundle (and the static rotating-off-bottom hookload,
    N, when known), each a sentence; empty for a sensible plan."""
    found = []
    steel = float(np.min(bundle.segment_density))
    if bundle.fluid_density >= steel:
        found.append(
            f"the mud ({bundle.fluid_density:.0f} kg/m3) is as dense as or denser than the "
            f"string's steel ({steel:.0f} kg/m3): the string floats (buoyed weight "
            f"{float(bundle.weight_buoyed.sum()) / 1e3:.1f} kN); check fluid.density and "
            "its unit (ppg, sg, kg/m3)")
    if static_hookload is not None and static_hookload < 0:
        found.append(
            f"the static hookload is negative ({static_hookload / 1e3:.1f} kN): the rig would "
            "have to push the string into the hole; check fluid.density, the string's "
            "linear_mass and rig.block_weight")
    return found


def warn_absurd(bundle, static_hookload: float | None = None) -> list[str]:
    """absurd_inputs, each also issued as a PhysicallyAbsurdWarning."""
    found = absurd_inputs(bundle, static_hookload)
    for text in found:
        warnings.warn(PhysicallyAbsurdWarning(f"drillsim: {text}"), stacklevel=2)
    return found
