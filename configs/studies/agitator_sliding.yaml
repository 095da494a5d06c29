# Paper section 8 (Sarker, Rideout & Butt 2017): an agitator in the lateral of the shipped
# horizontal well while slide drilling (top drive locked, mud motor drilling), the
# autodriller holding 60 kN of surface WOB. Frequency x amplitude x placement; amplitude
# 0 kN is the run without the tool. Equal-energy pairs (F_a^2 f constant): 40 kN at 5 Hz
# and 20 kN at 20 Hz. Run: python scripts/run_studies.py agitator_sliding
description: agitator frequency x amplitude x placement while sliding
base: ../horizontal_well.yaml
grid:
  operation.mode: [sliding]
  operation.wob_setpoint: ["60 kN"]
  simulation.duration: [40]
  string.agitator.frequency: [5, 10, 15, 20]
  string.agitator.force_amplitude: ["0 kN", "20 kN", "40 kN"]
# placement: the drill pipe between the agitator and the MWD collar (string.4) sets the
# agitator's distance to the bit, about 146, 246 and 496 m; the pipe above the agitator
# (string.2) shortens or lengthens by the same amount so the string still fits the hole
cases:
  - {string.4.length: 120, string.2.length: 1617.7}
  - {string.4.length: 220, string.2.length: 1517.7}
  - {string.4.length: 470, string.2.length: 1267.7}
output: ../../runs/agitator_sliding
