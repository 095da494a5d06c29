"""Replay: recorded surface channels against time drive the set points of a run.

`operation.replay: {file, columns, max_gap}` names a CSV or LAS log read with the
conventions of every drillsim table (drillsim.fieldfile: '#' comments, the delimiter,
file lines; a LAS file's rows are numbered from its ~A section, its curve units used,
a few common mnemonics known: LAS_MNEMONICS) and of tune-friction's field data: a
column named ``<channel>_<unit>``
carries its unit (``time_s``, ``surface_rpm``, ``block_position_m``, ``flow_rate_gpm``,
``wob_setpoint_kN``, ``hookload_kN``, ``surface_torque_kNm``), any other header is mapped
with ``columns: {channel: "HEADER[:UNIT]"}`` (tune-friction's ``--column``).

Channels (all but `time` optional):

* ``time``: strictly increasing, no step longer than `max_gap`; the run starts at the
  first row (t = 0 there);
* ``surface_rpm``: the quill speed set point, interpolated linearly between rows;
* ``block_position`` (height, rising when pulling) or ``block_speed`` (its rate, rising
  positive): the drawworks moves the block through the recorded positions, at the
  mean velocity of each interval (positions linear between rows); without either the
  mode decides (the autodriller while drilling, the brake otherwise);
* ``flow_rate``, ``wob_setpoint``: held from each row to the next;
* ``mode``: the operating mode of each row (words, as operation.mode), else
  operation.mode throughout;
* ``hookload``, ``surface_torque``: recordings, stored beside the simulated ones as
  /field/hookload and /field/surface_torque (interpolated to the samples) so that
  `drillsim summary` gives the residuals.

Each interval between rows becomes one phase of a program (drillsim.program) whose set
points change linearly over the interval. Every problem with the log is a
FieldDataError (exit code 2) naming the file and the line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drillsim.config.schema import MODES, WellPlan
from drillsim.errors import FieldDataError
from drillsim.fieldfile import Table, TableFileError, column, read_table, split_unit_suffix
from drillsim.paths import resolve_relative
from drillsim.program import ProgramPhase

# channel -> quantity kind of drillsim.units (None: words)
CHANNELS: dict[str, str | None] = {
    "time": "time",
    "surface_rpm": "rotary_speed",
    "block_position": "length",
    "block_speed": "speed",
    "flow_rate": "flow_rate",
    "wob_setpoint": "force",
    "hookload": "force",
    "surface_torque": "torque",
    "mode": None,
}
IMPLIED_UNIT = {"surface_rpm": "rpm"}
EXAMPLE_UNIT = {"time": "s", "rotary_speed": "rpm", "length": "m", "speed": "m_per_s",
                "flow_rate": "gpm", "force": "kN", "torque": "kNm"}
RECORDED = ("hookload", "surface_torque")  # stored under /field/, not driven

READ_MESSAGES = {
    "missing": "replay file not found: {path}",
    "folder": "{path} is a folder, not a replay log",
    "encoding": "{path} is not UTF-8 text ({cause}); save it as UTF-8 CSV",
    "unreadable": "cannot read {path}: {cause}",
}

# suffix spellings of the field files that pint does not read as written
_SUFFIX_WORDS = {"knm": "kN*m", "nm": "N*m", "kn_m": "kN*m", "n_m": "N*m", "ftlbf": "ft*lbf",
                 "kftlbf": "1000*ft*lbf", "m3_per_s": "m**3/s", "m3s": "m**3/s",
                 "l_per_min": "L/min", "lpm": "L/min", "m_per_h": "m/h", "m_per_s": "m/s",
                 "ft_per_h": "ft/h", "rad_per_s": "rad/s", "klbf": "klbf"}


@dataclass
class ReplayLog:
    """A replay log in plan units (SI; rpm for rotary speed), time from the first row."""

    path: Path
    time: np.ndarray  # s, from 0
    values: dict[str, np.ndarray] = field(default_factory=dict)
    modes: list[str] | None = None
    lines: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def duration(self) -> float:
        return float(self.time[-1])


def _factor(unit: str, kind: str, where: str) -> float:
    """Plan-unit factor of `unit` for a channel of `kind`; FieldDataError otherwise."""
    from drillsim.units import UnitParseError, to_plan_unit

    text = unit.strip()
    spelled = _SUFFIX_WORDS.get(text.lower().replace(" ", "_"), text.replace("_per_", "/"))
    try:
        return to_plan_unit(f"1 {spelled}", kind)
    except UnitParseError:
        raise FieldDataError(f"{where}: unknown unit {unit!r} for a {kind.replace('_', ' ')}"
                             ) from None


# common LAS mnemonics of the channels (upper case); the unit is the curve's
LAS_MNEMONICS = {"TIME": "time", "ETIM": "time", "RPM": "surface_rpm", "SRPM": "surface_rpm",
                 "RPMA": "surface_rpm", "BPOS": "block_position", "BLKPOS": "block_position",
                 "HKLD": "hookload", "HKLA": "hookload", "TQA": "surface_torque",
                 "TORQ": "surface_torque", "STOR": "surface_torque", "MFIA": "flow_rate",
                 "FLWI": "flow_rate", "FLOW": "flow_rate"}


def _las_table(path: Path) -> tuple[Table, dict[str, str]]:
    """A LAS log as the rows of a table (curve mnemonics as headers, rows numbered from
    the ~A section) and the unit of each curve."""
    if not path.is_file():
        raise FieldDataError(f"replay file not found: {path}")
    import lasio

    try:
        las = lasio.read(str(path), ignore_header_errors=False)
    except Exception as exc:  # lasio raises many types for malformed files
        raise FieldDataError(f"{path} cannot be read as LAS: {type(exc).__name__}: {exc}"
                             ) from None
    curves = list(las.curves)
    if not curves:
        raise FieldDataError(f"{path}: the LAS file has no curves (~C section empty)")
    header = [c.mnemonic for c in curves]
    columns = [np.asarray(c.data) for c in curves]
    rows = [(r + 1, [str(col[r]) for col in columns]) for r in range(len(columns[0]))]
    units = {c.mnemonic: (c.unit or "").strip() for c in curves if (c.unit or "").strip()}
    return Table(path, 1, header, rows), units


def _column_maps(columns: dict[str, str], path: Path) -> dict[str, tuple[str, str | None]]:
    """channel -> (header, unit or None) of `operation.replay.columns`."""
    maps = {}
    for channel, text in columns.items():
        if channel not in CHANNELS:
            raise FieldDataError(f"{path}: operation.replay.columns: unknown channel "
                                 f"{channel!r}; channels are " + ", ".join(CHANNELS))
        header, unit = (text.rsplit(":", 1) if ":" in text else (text, None))
        maps[channel] = (header.strip(), unit.strip() if unit else None)
    return maps


def read_replay(plan: WellPlan, base_dir: Path | str | None) -> ReplayLog:
    """Read and check the log of `plan.operation.replay`."""
    replay = plan.operation.replay
    path = resolve_relative(replay.file, base_dir) if base_dir is not None else Path(replay.file)
    curve_units: dict[str, str] = {}
    if path.suffix.lower() == ".las":
        table, curve_units = _las_table(path)
    else:
        try:
            table = read_table(path)
        except TableFileError as exc:
            raise FieldDataError(exc.message(READ_MESSAGES)) from None
    if table.empty or not table.rows:
        raise FieldDataError(f"{path} holds no rows: expected a header and rows of time_s, "
                             "surface_rpm, block_position_m, ...")
    maps = _column_maps(replay.columns, path)
    by_header = {h.lower(): i for i, h in enumerate(table.header)}
    found: dict[str, tuple[int, str | None]] = {}
    for channel, (header, unit) in maps.items():
        if header.lower() not in by_header:
            raise FieldDataError(f"{path} line {table.header_line}: operation.replay.columns."
                                 f"{channel}: no column {header!r}; columns found: "
                                 + ", ".join(table.header))
        index = by_header[header.lower()]
        if unit is None:
            split = split_unit_suffix(table.header[index], CHANNELS)
            unit = split[1] if split is not None and split[0] == channel else None
        found[channel] = (index, unit or curve_units.get(table.header[index]))
    mapped = {index for index, _ in found.values()}
    for index, header in enumerate(table.header):
        if index in mapped:
            continue
        split = split_unit_suffix(header, CHANNELS)
        if split is None and header.upper() in LAS_MNEMONICS:
            split = (LAS_MNEMONICS[header.upper()], None)
        if split is None:
            raise FieldDataError(
                f"{path} line {table.header_line}: unknown column {header!r}; a replay log "
                "has the channels " + ", ".join(CHANNELS) + " (with a unit suffix, e.g. "
                "time_s), or map a column with operation.replay.columns")
        channel, unit = split
        unit = unit or curve_units.get(header)
        if channel in found:
            raise FieldDataError(f"{path} line {table.header_line}: two columns give "
                                 f"{channel}; keep one")
        found[channel] = (index, unit)
    if "time" not in found:
        raise FieldDataError(f"{path} line {table.header_line}: no time column; name it "
                             "time_s (or time_min, ...) or map one with "
                             "operation.replay.columns: {time: 'HEADER:s'}")
    if "block_position" in found and "block_speed" in found:
        raise FieldDataError(f"{path} line {table.header_line}: give block_position or "
                             "block_speed, not both")
    lines = np.array([line for line, _ in table.rows], dtype=np.int64)
    log = ReplayLog(path, np.zeros(0), lines=lines)
    for channel, (index, unit) in found.items():
        kind = CHANNELS[channel]
        header = table.header[index]
        cells = column(table, index)
        if kind is None:  # the mode, in words
            modes = []
            for line, cell in cells:
                if cell not in MODES:
                    raise FieldDataError(f"{path} line {line}: mode {cell!r} is not one of "
                                         + ", ".join(MODES))
                modes.append(cell)
            log.modes = modes
            continue
        unit = unit or IMPLIED_UNIT.get(channel)
        if unit is None:
            raise FieldDataError(f"{path} line {table.header_line}: column {header!r} has no "
                                 f"unit; name it {channel}_UNIT (e.g. {channel}_"
                                 f"{EXAMPLE_UNIT[kind]}) or give it in "
                                 f"operation.replay.columns: {{{channel}: '{header}:UNIT'}}")
        factor = _factor(unit, kind, f"{path} line {table.header_line}: column {header!r}")
        values = np.empty(len(cells))
        for r, (line, cell) in enumerate(cells):
            try:
                values[r] = float(cell)
            except ValueError:
                raise FieldDataError(f"{path} line {line}: {header} = {cell!r} is not a "
                                     "number (a replay needs every value)") from None
            if not np.isfinite(values[r]):
                raise FieldDataError(f"{path} line {line}: {header} is not finite")
        log.values[channel] = values * factor
    time = log.values.pop("time")
    steps = np.diff(time)
    if steps.size == 0:
        raise FieldDataError(f"{path}: a replay needs at least two rows")
    bad = np.flatnonzero(steps <= 0.0)
    if bad.size:
        r = int(bad[0]) + 1
        raise FieldDataError(f"{path} line {lines[r]}: time {time[r]:g} s does not increase "
                             f"(the row before has {time[r - 1]:g} s)")
    gap = np.flatnonzero(steps > plan.operation.replay.max_gap)
    if gap.size:
        r = int(gap[0]) + 1
        raise FieldDataError(f"{path} line {lines[r]}: {steps[r - 1]:g} s since the row "
                             f"before, more than operation.replay.max_gap "
                             f"({plan.operation.replay.max_gap:g} s)")
    log.time = time - time[0]
    return log


def replay_phases(plan: WellPlan, log: ReplayLog) -> list[ProgramPhase]:
    """One program phase per interval of the log (drillsim.program.ProgramPhase)."""
    op = plan.operation
    t = log.time
    v = log.values
    # block velocity of each interval, downhole positive (height rises when pulling)
    if "block_position" in v:
        velocity = -np.diff(v["block_position"]) / np.diff(t)
    elif "block_speed" in v:
        velocity = -0.5 * (v["block_speed"][1:] + v["block_speed"][:-1])
    else:
        velocity = None
    phases = []
    for k in range(t.size - 1):
        update = {"ramp_time": float(t[k + 1] - t[k])}
        if "surface_rpm" in v:
            update["surface_rpm"] = float(v["surface_rpm"][k + 1])  # reached at row k + 1
        for name in ("flow_rate", "wob_setpoint"):
            if name in v:
                update[name] = float(v[name][k])
        if log.modes is not None:
            update["mode"] = log.modes[k]
        operation = op.model_copy(update=update)
        phases.append(ProgramPhase(
            k + 1, f"row {log.lines[k]}", operation, plan.top_drive.control, float(t[k]),
            float(t[k + 1]), block_velocity=None if velocity is None else float(velocity[k]),
            linear=True))
    return phases


def recorded_channels(log: ReplayLog) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """/field/<name> -> (time, values) of the recordings the log holds."""
    return {f"field/{name}": (log.time, log.values[name]) for name in RECORDED
            if name in log.values}


def write_surface_log(run_file: Path | str, path: Path | str, every: float = 0.5) -> int:
    """Write the surface channels of a run of a program as a replay log (CSV) with a row
    every `every` seconds: what a rig would record (the set points for the rpm, the
    flow and the WOB, the block height, the hookload and the torque) and the mode.
    Returns the number of rows. A synthetic log for checking a replay against its
    source (docs/studies/programs.md)."""
    import json

    import h5py

    with h5py.File(run_file, "r") as f:
        if "operation/phase" not in f:
            raise FieldDataError(f"{run_file} is not the run of a program (no /operation/phase)")
        t = f["time"][:]
        step = float(t[1] - t[0])
        stride = max(int(round(every / step)), 1)
        rows = np.arange(0, t.size, stride)
        modes = {p["number"]: p["mode"] for p in
                 json.loads(f.attrs["resolved_parameters"])["program"]}
        rpm = f["operation/top_drive_speed_setpoint"][:][rows] * 60.0 / (2.0 * np.pi)
        # height of the block, rising when pulling: minus its downhole displacement
        height = -f["surface/block_position"][:][rows]
        flow = f["operation/flow_rate"][:][rows]
        wob = f["operation/wob_setpoint"][:][rows] / 1e3
        hookload = f["surface/hookload"][:][rows] / 1e3
        torque = f["surface/torque"][:][rows] / 1e3
        phase = f["operation/phase"][:][rows]
        source = Path(run_file).name
    with open(path, "w", encoding="utf-8") as out:
        out.write(f"# synthetic surface log: the surface channels of {source} every "
                  f"{stride * step:g} s (drillsim.replay.write_surface_log)\n")
        out.write("time_s,surface_rpm,block_position_m,flow_rate_m3_per_s,wob_setpoint_kN,"
                  "hookload_kN,surface_torque_kNm,mode\n")
        for k, r in enumerate(rows):
            out.write(f"{t[r]:.6f},{rpm[k]:.6f},{height[k]:.9f},{flow[k]:.9g},{wob[k]:.6g},"
                      f"{hookload[k]:.6f},{torque[k]:.6f},{modes[int(phase[k])]}\n")
    return int(rows.size)
