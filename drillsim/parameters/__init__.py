"""Plan -> kernel parameters, one module per sub-model (STYLE.md items 4 and 6).

`drillsim.model.build_model` calls the builders in this order; each writes the node
parameter rows (NP, see `drillsim.layout`) and the scalars (SP) of its own sub-model
from the validated plan and the segment bundle, in SI:

- `string_chain`: masses, inertias, springs and their dampers, weights, geometry;
- `wall_contact`: the friction element and the normal-force settings;
- `rig`: hook and drill line;
- `operation`: set points, block mode and autodriller;
- `bit_rock`: the bit-rock law (yigit, detournay, spring);
- `top_drive`: the top-drive motor and its control;
- `agitator`, `mud_motor`: the downhole tools;
- `initial_state`: the friction-free static equilibrium the run starts from.

The variant codes of the kernels (`BIT_MODELS`, `TD_MODELS`, `BLOCK_*` ...) stay in
`drillsim.model`, which chooses the variants and passes their codes in. Plan checks that
need the built parameters (an operating point, the agitator's flow laws) are in
`drillsim.config.operating_point`.
"""
