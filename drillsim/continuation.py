"""Runs that continue: the `/state` group of a run file, and a run started from it.

A run file keeps, beside its time histories, everything the solver carries from one
sample to the next (`carried_state` of `drillsim.solvers`): the state vector y (node
positions and velocities, hook, quill, block, rock face, motor rotor, controller
integrals and lags), the friction-element states of every wall contact, the energy
accumulators, the aux values of the last step (the fixed step advances the rock face
with the ROP of the step before) and the global sample count. The group is rewritten
with every appended chunk, so an interrupted run can be continued as well as a
finished one.

`drillsim run plan.yaml --initial-state previous.h5` restores it: time goes on from the
last sample (so the start-up ramp, a function of time, is over and does not run again),
and with the fixed step the steps fall where they fell in the uninterrupted run. A
40 s run then equals a 20 s run continued for 20 s to the last bit. LSODA restarts its
own step-size history at the restored state, so there the two agree to the solver
tolerance only.

The state is only meaningful for the same string and discretisation: `identity` lists
what must match (nodes and their depths, segment masses, inertias and stiffnesses, the
friction law of each contact and the coupling, the mud-motor rotor, on or off bottom,
the integrator and its step); `check_match` names every difference. The operation's set
points, the controller and the friction coefficients may change: a new set point acts
as a step at the restored time. An operation program that continues a run starts at the
restored time, its first phase ramping from the restored quill speed and block velocity
(drillsim.program.ProgramRunner.continue_from).

Layout (new datasets; none of the time histories changes):
    /state/y (4 n + N_EXTRA), /state/friction (n, N_FRICTION_STATES),
    /state/energy (N_E), /state/aux (N_AUX)
    attributes: time (s), samples, method, format, identity (JSON), references (JSON:
    the bit-depth reference and the mechanical energy at the start of the first run, so
    the bit depth and the energy audit of a continued run go on from the original).
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drillsim import layout as L
from drillsim.errors import EXIT_INVALID_INPUT, DrillsimError

STATE_GROUP = "state"
STATE_FORMAT = 1

# (dataset, key of carried_state, units, description)
STATE_DATASETS = (
    ("y", "y", "SI (per entry, drillsim.layout)",
     ("state vector at the last sample: x, v, theta, omega of every node, then the extra "
      "states named in the attribute extra_states")),
    ("friction", "friction", "SI (per column, drillsim.layout)",
     "friction-element states of every wall contact at the last sample (fixed step)"),
    ("energy", "energy", "J", "energy accumulators (cumulative work terms) at the last sample"),
    ("aux", "aux", "SI (per entry, drillsim.layout)",
     ("auxiliary values of the last step (fixed step; its ROP advances the rock face in "
      "the next step)")),
)

# identity entries: (key, what it is, in a message)
IDENTITY_LABELS = {
    "n_nodes": "number of nodes",
    "node_md": "node measured depths (m)",
    "segment_mass": "segment masses (kg)",
    "segment_inertia": "segment rotational inertias (kg m2)",
    "segment_k_axial": "segment axial stiffnesses (N/m)",
    "segment_k_torsion": "segment torsional stiffnesses (N m/rad)",
    "friction_laws": "wall-friction law of each node (codes of drillsim.kernels.friction_laws)",
    "friction_coupling": "simulation.friction_coupling",
    "mud_motor": "mud-motor rotor (flow through a motor)",
    "on_bottom": "bit on bottom (drilling or sliding)",
    "method": "simulation.integrator.method",
    "dt": "time step (s)",
    "output_interval": "simulation.output.interval (s)",
}


class InitialStateError(DrillsimError):
    """An initial state that cannot start this run (missing, older file, mismatch)."""

    exit_code = EXIT_INVALID_INPUT


@dataclass
class SavedState:
    """The `/state` group of a run file, read back."""

    path: Path
    time: float  # s, time of the state (the file's last sample)
    samples: int  # global sample count
    carried: dict  # as `carried_state` of the solver that wrote it
    identity: dict
    references: dict  # bit_md0 (m), x_bit0 (m), mech0 (J)


def identity(model, solver) -> dict:
    """What a continuation must share with the run it continues (JSON values)."""
    bundle = model.bundle
    dt = getattr(solver, "dt", None)
    return {
        "n_nodes": int(model.n),
        "node_md": [float(v) for v in bundle.md_node],
        "segment_mass": [float(v) for v in bundle.mass],
        "segment_inertia": [float(v) for v in bundle.inertia],
        "segment_k_axial": [float(v) for v in bundle.k_axial],
        "segment_k_torsion": [float(v) for v in bundle.k_torsion],
        "friction_laws": [float(v) for v in model.NP[L.NP_LAW]],
        "friction_coupling": str(model.plan.simulation.friction_coupling),
        "mud_motor": bool(model.motor),
        "on_bottom": model.bit_model != "off_bottom",
        "method": solver.name,
        "dt": float(dt) if dt is not None else None,
        "output_interval": float(solver.sample_interval),
    }


def fresh_references(model, mech0: float) -> dict:
    """The references of a run that starts from the static state: the bit depth is
    bit_md0 + (x_bit - x_bit0), the energy audit counts from mech0."""
    return {"bit_md0": float(model.bundle.bit_depth), "x_bit0": float(model.y0[model.n - 1]),
            "mech0": float(mech0)}


def _mode_name(on_bottom: bool) -> str:
    return "on bottom (drilling or sliding)" if on_bottom else "off bottom"


def _describe(key: str, saved, current) -> str:
    label = IDENTITY_LABELS.get(key, key)
    if key == "on_bottom":
        return (f"the run continued was {_mode_name(bool(saved))}, this plan is "
                f"{_mode_name(bool(current))}: the rock face of one is no state of the "
                f"other; start this mode from a run in a mode of the same kind")
    if isinstance(saved, list) and isinstance(current, list):
        if len(saved) != len(current):
            return f"{label}: {len(saved)} in the file, {len(current)} here"
        first = next(i for i, (a, b) in enumerate(zip(saved, current)) if a != b)
        count = sum(1 for a, b in zip(saved, current) if a != b)
        return (f"{label} differ at {count} of {len(saved)} nodes, first at node {first}: "
                f"{saved[first]!r} in the file, {current[first]!r} here")
    return f"{label}: {saved!r} in the file, {current!r} here"


def differences(saved: dict, current: dict) -> list[str]:
    """Every entry of the identity that differs, as a sentence; [] when they match."""
    found = []
    if saved.get("n_nodes") != current.get("n_nodes"):
        # per-node lists of different lengths say nothing more
        return [_describe("n_nodes", saved.get("n_nodes"), current.get("n_nodes"))
                + " (another string or another segmentation)"]
    for key, value in current.items():
        if key not in saved:
            found.append(f"{IDENTITY_LABELS.get(key, key)}: not recorded in the file")
        elif saved[key] != value:
            found.append(_describe(key, saved[key], value))
    return found


def check_match(saved: SavedState, current: dict) -> None:
    """InitialStateError (exit 2) naming what differs between the state's run and this
    one."""
    found = differences(saved.identity, current)
    if found:
        lines = "\n".join(f"  - {text}" for text in found)
        raise InitialStateError(f"initial state {saved.path} is from another string or "
                                f"discretisation; it differs in:\n{lines}")


# --------------------------------------------------------------------------- writing
def write_state(f, carried: dict, ident: dict, references: dict) -> None:
    """Write (or overwrite) the `/state` group of the open run file `f` with the solver's
    `carried_state`; the identity and references are written with the group."""
    group = f.get(STATE_GROUP)
    if group is None:
        group = f.create_group(STATE_GROUP)
        group.attrs["format"] = STATE_FORMAT
        group.attrs["method"] = ident["method"]
        group.attrs["identity"] = json.dumps(ident)
        group.attrs["references"] = json.dumps(references)
        group.attrs["extra_states"] = json.dumps(list(L.EXTRA_NAMES))
    for name, key, units, description in STATE_DATASETS:
        if key not in carried:
            continue
        values = np.asarray(carried[key], dtype="f8")
        ds = group.get(name)  # one lookup: this runs at every append
        if ds is not None and ds.shape == values.shape:
            ds[...] = values
        else:
            if ds is not None:
                del group[name]
            ds = group.create_dataset(name, data=values)
            ds.attrs["units"] = units
            ds.attrs["description"] = description
            ds.attrs["long_name"] = description  # the CF name of the attribute
    group.attrs["time"] = float(carried["time"])
    group.attrs["samples"] = int(carried["samples"])


# --------------------------------------------------------------------------- reading
def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def read_state(path: Path | str) -> SavedState:
    """The state of the last sample of the run file `path`; InitialStateError (exit 2)
    for a file that is not a run, has no state (an older drillsim) or whose state is not
    that of its last sample (a run that failed)."""
    from drillsim.summary import RunFileError, open_run

    path = Path(path)
    try:
        f = open_run(path)
    except RunFileError as exc:
        raise InitialStateError(f"initial state: {exc}") from None
    with f:
        if "time" not in f:
            raise InitialStateError(f"initial state {path} is not a drillsim run file "
                                    f"(no /time)")
        group = f.get(STATE_GROUP)
        if group is None or "y" not in group or "identity" not in group.attrs:
            raise InitialStateError(
                f"initial state {path} holds no /state group: it was written by a drillsim "
                f"older than the continuation of runs (or is not a run file); run it again "
                f"with this version to continue from it")
        times = f["time"]
        last = float(times[-1]) if times.shape[0] else math.nan
        carried = {key: group[name][()] for name, key, _, _ in STATE_DATASETS if name in group}
        time = float(group.attrs["time"])
        samples = int(group.attrs["samples"])
        carried["time"] = time
        carried["samples"] = samples
        ident = json.loads(_text(group.attrs["identity"]))
        references = json.loads(_text(group.attrs["references"]))
    if time != last:
        raise InitialStateError(
            f"initial state {path}: its state is at t = {time:.6g} s but its last sample at "
            f"t = {last:.6g} s (the run failed there, its state was not finite); continue "
            f"from a run that ended without an error")
    for key, values in carried.items():
        if isinstance(values, np.ndarray) and not np.all(np.isfinite(values)):
            raise InitialStateError(f"initial state {path}: /state/{key} is not finite")
    return SavedState(path, time, samples, carried, ident, references)


def state_digest(path: Path | str) -> str:
    """A short hash of the `/state` group of a run file (its values, identity and time):
    a study's case files made from another state are not reused."""
    import h5py

    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        group = f[STATE_GROUP]
        for name, _, _, _ in STATE_DATASETS:
            if name in group:
                h.update(name.encode() + b"\0" + np.ascontiguousarray(group[name][()]).tobytes())
        for key in ("time", "samples", "identity", "references"):
            h.update(key.encode() + b"\0" + _text(group.attrs.get(key, "")).encode())
    return h.hexdigest()[:16]
