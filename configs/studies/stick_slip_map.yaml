# The 2012 finding (Sarker, Rideout & Butt, vertical model): low bit speed and high WOB
# cause stick-slip with a PDC bit; more rpm or less WOB removes it. A map over surface
# rpm x WOB for rotary drilling of the horizontal well, with a stiff PI speed loop and
# with the soft-torque controller. Run: python scripts/run_studies.py stick_slip_map
description: stick-slip map, surface rpm x WOB, pi vs soft_torque
base: ../horizontal_well_rotary.yaml
grid:
  simulation.duration: [40]
  operation.ramp_time: [5]
  top_drive.control: [pi, soft_torque]
  operation.surface_rpm: [40, 60, 80, 100, 120]
  operation.wob_setpoint: ["40 kN", "60 kN", "80 kN", "100 kN", "120 kN"]
output: ../../runs/stick_slip_map
