# A small agitator sweep of the shipped horizontal well, drilling with 60 kN of surface
# WOB: agitator frequency x force amplitude, 6 cases of 3 s. For the documentation
# (docs/batch.md), the sweep benchmark (scripts/bench_sweep.py) and the tests.
# Run:  drillsim sweep configs/studies/agitator_sweep_demo.yaml --workers 2
description: agitator frequency x force amplitude, horizontal well, drilling (demo)
base: ../horizontal_well.yaml
grid:
  operation.mode: [drilling]
  simulation.duration: [3]
  string.agitator.frequency: ["8 Hz", "12 Hz", "16 Hz"]
  string.agitator.force_amplitude: ["10 kN", "30 kN"]
output: ../../runs/agitator_sweep_demo
