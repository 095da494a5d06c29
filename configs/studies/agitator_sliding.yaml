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
  # drill pipe between the agitator and the MWD collar: agitator about 150, 250, 500 m
  # behind the bit
  string.4.length: [120, 220, 470]
output: ../../runs/agitator_sliding
