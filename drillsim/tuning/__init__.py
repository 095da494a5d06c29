"""Friction-factor tuning on field data (MODEL.md 8), with the static soft-string model
(MODEL.md 2.1) as the forward model.

Observations
------------
Channels (per row of a field file, `drillsim.fielddata`), each against the bit depth:

| channel | model | kind |
|---|---|---|
| `pick_up_hookload` | T_top(pick-up, T_bit = 0) + B | broomstick |
| `slack_off_hookload` | T_top(slack-off, T_bit = 0) + B | broomstick |
| `rotating_hookload` | T_top(rotating, T_bit = 0) + B | broomstick |
| `off_bottom_torque` | mu_c A_c + mu_o A_o | broomstick |
| `hookload` (on bottom) | T_top(rotating, T_bit = -WOB) + B | drilling log |
| `surface_torque` (on bottom) | mu_c A_c(WOB) + mu_o A_o(WOB) + c_b WOB D_bit / 3 | drilling log |

where B is the block (travelling block + top drive) weight, A_c and A_o the integrals
of N r_c over the cased and the open segments of the rotating string (eq. 2.1-2.2; the
rotating normal force does not depend on mu, so torque is linear in mu), D_bit the bit
diameter (per row from a `bit_diameter` column, else the plan's bit) and c_b the bit
torque coefficient (TOB = c_b WOB D_bit / 3, a uniform-pressure flat-bottom bit with
a friction coefficient c_b). B and c_b are nuisance parameters: fitted and reported.

Modules, one job each
---------------------
- `observations`: channels, row selection (depth range, on bottom, rotating, stale
  values), depth checks; `parse_range`.
- `depths`: the string and its segment bundle at each bit depth (`DepthSet`).
- `forward`: the forward model (`ForwardModel.predict`).
- `fit`: `Fitter`, `FitOptions`, `FitResult`: robust least squares and uncertainty.
- `workflow`: `tune`, the whole fit of one field file (`TuneOutcome`).
- `report`: `result_dict` (JSON), `yaml_snippet`, `set_overrides`, sanity notes.
- `plots`: `plot`, the broomstick and drilling-log figures.
- `confirmation`: `confirm`, the dynamic model at a few depths against the static one.
- `timelog`: rig time logs: the trips in them (`find_trips`), tally resets, break-over,
  the block weight from the in-slips samples.
- `trips`: the string at each sample (`string_changes`), the trip model with a mass
  scale, `fit_trips`, the adequacy terms (trip speed, hoisting drag offset).
- `trips_workflow`: `tune_time_log`, its report and table; `trips_plot`: the time-based
  broomstick.

The numba kernels (`trip_tops`, `rotating_tops`) are in drillsim/kernels/broomstick.py.
Every name below is importable from `drillsim.tuning` itself.
"""

from drillsim.tuning.confirmation import confirm
from drillsim.tuning.depths import DepthSet, bundle_at_depth, string_at_depth
from drillsim.tuning.fit import (
    BIT_COEF_BOUNDS,
    HUBER_SCALE,
    MU_BOUNDS,
    MU_START,
    NOT_IDENTIFIABLE_STDERR,
    PARAM_UNITS,
    FitOptions,
    FitResult,
    Fitter,
    channel_stats,
    huber_kappa,
)
from drillsim.tuning.forward import ForwardModel
from drillsim.tuning.observations import (
    BROOMSTICK_CHANNELS,
    CHANNEL_LABEL,
    CHANNELS,
    DRILLING_CHANNELS,
    HOOKLOAD_CHANNELS,
    PLAUSIBLE,
    TORQUE_CHANNELS,
    Observations,
    Selection,
    check_depths,
    parse_range,
    select_observations,
)
from drillsim.tuning.plots import plot
from drillsim.tuning.report import result_dict, sanity_notes, set_overrides, yaml_snippet
from drillsim.tuning.timelog import is_time_log
from drillsim.tuning.trips_workflow import format_time_log_report
from drillsim.tuning.workflow import TuneOutcome, tune

__all__ = [
    "BIT_COEF_BOUNDS", "BROOMSTICK_CHANNELS", "CHANNELS", "CHANNEL_LABEL", "DRILLING_CHANNELS",
    "HOOKLOAD_CHANNELS", "HUBER_SCALE", "MU_BOUNDS", "MU_START", "NOT_IDENTIFIABLE_STDERR",
    "PARAM_UNITS", "PLAUSIBLE", "TORQUE_CHANNELS",
    "DepthSet", "FitOptions", "FitResult", "Fitter", "ForwardModel", "Observations",
    "Selection", "TuneOutcome",
    "bundle_at_depth", "channel_stats", "check_depths", "confirm", "huber_kappa",
    "format_time_log_report", "is_time_log",
    "parse_range", "plot", "result_dict", "sanity_notes", "select_observations",
    "set_overrides", "string_at_depth", "tune", "yaml_snippet",
]
