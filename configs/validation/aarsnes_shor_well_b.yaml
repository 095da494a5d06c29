name: Aarsnes & Shor (2018) Well B, bit off bottom (peer-model comparison)
description: >
  The off-bottom torsional start-up "Well B" of Aarsnes & Shor (2018, J. Petroleum Sci.
  Eng. 163:712-721) as their public code runs it (repository Open-Source-Drilling-
  Community/Aarsnes-and-Shor-Torsional-Model, commit 6700240: parameters_WellB.m, MAIN.m,
  torsionalWaveStep.m; MD 2500 m, mu 0.3, fRat 0.65, 40 rpm). Their model is torsional
  only: a pipe (2270 m) and an averaged collar section (230 m) as a 1-D wave equation
  with a wall-friction torque per metre F = mu g sin(inc) rho A r_o (air weight, no
  tension term), a free bit, and a PI top drive. Every value below names the variable of
  theirs it comes from; where drillsim's model differs the comment says how the value
  was chosen to give the same torsional dynamics. Peer metrics:
  docs/validation/data/aarsnes_shor_well_b_peer.json; comparison:
  scripts/validation/compare_well_b.py.
  Their friction law (static level mu below o_thres = 1.5 rad/s, holding the cell when
  the torque needed is within mu N r; kinetic level fRat mu above) is drillsim's
  `threshold` law with threshold_speed = 1.5 rad/s x the contact radius of each section.
  Result (docs/validation/aarsnes_shor_well_b.md, scripts/validation/run_well_b.py):
  full stick-slip as theirs, period 10.22 s against 10.00, surface torque 6.81-25.34
  against 6.19-24.60 kN m, bit 0-128.7 against 0-121.8 rpm, stuck 0.401 against 0.428;
  with the band narrowed to 0.01 rad/s both settle to steady rotation, as does this
  plan with the laws removed (drillsim's element law).

# Their inclination is interp1(MD_prof = [0 500 1600 4000], inc_prof = [0 0 60 60]):
# vertical to 500 m, a build linear in MD to 60 deg at 1600 m, then 60 deg. Their wall
# force is the weight term only, N' = rho A g sin(inc). drillsim's soft-string normal
# force in a build under tension is |T dinc - W sin(inc)|, which moves most of the build's
# friction to its top (about 2.6 kN m of torque in 500-1000 m instead of their 0.6).
# To give their N' exactly, the build is a staircase: 90 m holds at their inclination at
# the hold's middle, joined by 10 m kinks (one 10 m segment each) whose wall friction is
# zero (wellbore below). In a hold N' = W sin(inc), whatever the tension, as theirs.
trajectory:
  survey:
    md:          [0, 500, 510, 600, 610, 700, 710, 800, 810, 900, 910, 1000, 1010, 1100, 1110, 1200, 1210, 1300, 1310, 1400, 1410, 1500, 1510, 1600, 1610, 1700, 2500]
    inclination: [0, 0, 3, 3, 8.4545, 8.4545, 13.9091, 13.9091, 19.3636, 19.3636, 24.8182, 24.8182, 30.2727, 30.2727, 35.7273, 35.7273, 41.1818, 41.1818, 46.6364, 46.6364, 52.0909, 52.0909, 57.5455, 57.5455, 60, 60, 60]
    azimuth:     [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]

# Their friction: f_thres = mu = 0.3 (static), kinetic = fRat mu = 0.65 x 0.3 = 0.195.
# Both scaled by 9.81 / 9.80665 (their g = 9.81, drillsim's standard gravity) so the
# friction torque per metre is theirs to the digit: 0.3001025 / 0.1950666.
# In each 90 m hold the factor xF (comment) puts their friction of the whole 100 m
# interval (hold and kink, integral of sin(inc) over their linear build) on the hold.
# Their model has no hole diameter; 0.5 m only has to clear the collar OD (below).
wellbore:
  - {type: open, bottom_md: 500, diameter: 0.5, friction: {static: 0.3001025, kinetic: 0.1950666, law: threshold, threshold_speed: 0.10990}}   # vertical: no wall contact (sin 0 = 0)
  - {type: open, bottom_md: 510, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 600, diameter: 0.5, friction: {static: 0.3030434, kinetic: 0.1969782, law: threshold, threshold_speed: 0.10990}}   # x1.009800: their 500-600 m friction on 90 m
  - {type: open, bottom_md: 610, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 700, diameter: 0.5, friction: {static: 0.3226434, kinetic: 0.2097182, law: threshold, threshold_speed: 0.10990}}   # x1.075111: their 600-700 m friction on 90 m
  - {type: open, bottom_md: 710, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 800, diameter: 0.5, friction: {static: 0.3269107, kinetic: 0.2124920, law: threshold, threshold_speed: 0.10990}}   # x1.089330: their 700-800 m friction on 90 m
  - {type: open, bottom_md: 810, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 900, diameter: 0.5, friction: {static: 0.3288030, kinetic: 0.2137219, law: threshold, threshold_speed: 0.10990}}   # x1.095636: their 800-900 m friction on 90 m
  - {type: open, bottom_md: 910, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1000, diameter: 0.5, friction: {static: 0.3298867, kinetic: 0.2144263, law: threshold, threshold_speed: 0.10990}}   # x1.099247: their 900-1000 m friction on 90 m
  - {type: open, bottom_md: 1010, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1100, diameter: 0.5, friction: {static: 0.3305994, kinetic: 0.2148896, law: threshold, threshold_speed: 0.10990}}   # x1.101622: their 1000-1100 m friction on 90 m
  - {type: open, bottom_md: 1110, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1200, diameter: 0.5, friction: {static: 0.3311118, kinetic: 0.2152226, law: threshold, threshold_speed: 0.10990}}   # x1.103329: their 1100-1200 m friction on 90 m
  - {type: open, bottom_md: 1210, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1300, diameter: 0.5, friction: {static: 0.3315040, kinetic: 0.2154776, law: threshold, threshold_speed: 0.10990}}   # x1.104636: their 1200-1300 m friction on 90 m
  - {type: open, bottom_md: 1310, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1400, diameter: 0.5, friction: {static: 0.3318191, kinetic: 0.2156824, law: threshold, threshold_speed: 0.10990}}   # x1.105686: their 1300-1400 m friction on 90 m
  - {type: open, bottom_md: 1410, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1500, diameter: 0.5, friction: {static: 0.3320820, kinetic: 0.2158533, law: threshold, threshold_speed: 0.10990}}   # x1.106562: their 1400-1500 m friction on 90 m
  - {type: open, bottom_md: 1510, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1600, diameter: 0.5, friction: {static: 0.3323085, kinetic: 0.2160005, law: threshold, threshold_speed: 0.10990}}   # x1.107317: their 1500-1600 m friction on 90 m
  - {type: open, bottom_md: 1610, diameter: 0.5, friction: {static: 0.0, kinetic: 0.0}}   # kink: frictionless
  - {type: open, bottom_md: 1700, diameter: 0.5, friction: {static: 0.3334472, kinetic: 0.2167407, law: threshold, threshold_speed: 0.10990}}   # x1.111111: their 1600-1700 m friction on 90 m
  - {type: open, bottom_md: 2270, diameter: 0.5, friction: {static: 0.3001025, kinetic: 0.1950666, law: threshold, threshold_speed: 0.10990}}   # tangent: the pipe; their o_thres 1.5 rad/s x Pro 0.073265 m
  - {type: open, bottom_md: 2500, diameter: 0.5, friction: {static: 0.3001025, kinetic: 0.1950666, law: threshold, threshold_speed: 0.32993}}   # tangent: the collar; 1.5 rad/s x the equivalent tube's r_c 0.219947 m

# Their wall friction acts on the string's weight in air (no buoyancy) and they have no
# mud: the smallest fluid density drillsim takes, so the buoyancy factor is 1.
fluid: {density: 0.001}

# Their Gp = 61e9 Pa (pipe shear modulus), rho = 7850 kg/m3. drillsim has one material;
# their collar Gc = 67e9 Pa is folded into the collar's equivalent geometry below.
# Axial properties do not exist in their model; E keeps drillsim's default.
material: {shear_modulus: 61.0e9, density: 7850}

string:
  # Their pipe: Pro = 0.146529/2, Pri = 0.123024/2 m, Jp = pi/2 (Pro^4 - Pri^4),
  # Ap = pi (Pro^2 - Pri^2), mass rho Ap (no tool joints), friction radius Pro:
  # drillsim's defaults for a tube of that OD and ID. Length Lp = MD - Lc = 2270 m.
  - {type: drill_pipe, length: 2270, od: 0.146529, id: 0.123024}
  # Their collar section (Lc = 230 m) is one averaged tube: Jc = pi sum(L pi (OD^4 -
  # ID^4)/32)/sum(L) = 4.7067e-4 m4 (the leading pi is in their file: three times the
  # polar moment of their BHA tally, 1.4982e-4), Ac = 0.022866 m2, Cro = 0.097129 m, with
  # Gc = 67e9 but their wave speed c_t = sqrt(Gp/rho). So their collar carries a torque
  # Jc Gc f, has a rotational inertia Jc Gc / c_t^2 = 4.0582 kg m per metre in the wave
  # transport, and a wall torque per metre mu g sin(inc) rho Ac Cro applied to an inertia
  # Jc rho, i.e. Gc/Gp = 1.098 times that on the wave inertia. The tube below (drillsim
  # material G = 61e9, default mass rho A, contact radius OD/2) has the same three:
  #   G I_p = Jc Gc = 3.1535e7 N m2,  rho I_p = 4.0582 kg m,  A OD/2 = Ac Cro Gc/Gp.
  # (drillsim wants a contact radius >= OD/2, hence a thin large tube; its weight, 87 kg/m
  # against their 179.5, only enters drillsim's axial tension, which no hold's N' uses.)
  # 229.7 m + the 0.3 m bit = their Lc.
  - {type: collar, length: 229.7, od: 0.4398940926096703, id: 0.42353908912280325}
  # Their bit end is free (tb = 0) and has no inertia: a 1 kg bit, only so the string
  # ends in a bit. Off bottom it never touches rock.
  - {type: bit, diameter: 0.44, length: 0.3, mass: 1.0}

# Their top drive (MAIN.m): I_TD dOtd/dt = tau_Motor - tau_pipe_top, with
# tau_Motor = 38e3 (w_sp - Otd) + 100e3 int(w_sp - Otd) dt (N m s/rad, N m/rad; the
# paper's "kNm per m/s" is per rad/s in the code), I_TD = 2900 kg m2 (parameters_WellB).
# Their torque is held over each 0.01 s step (a 5 ms mean delay): torque_lag 5 ms.
# The breakdown torque of drillsim's default motor (89 kN m at the quill) is far above
# the 25 kN m peak, so the PI never saturates, as theirs (no limit).
top_drive: {model: induction, control: pi, kp: 38.0e3, ki: 100.0e3, inertia: 2900, torque_lag: 0.005}

# Their set point: w_sp += (40 rpm - w_sp) dt / 1 s each 0.01 s step, a first-order lag
# of 1 s from rest. drillsim's ramp is a smooth step; a 2 s ramp has the same lost
# angle (integral of set point minus ramp = 1 s x 40 rpm), so the twist built in the
# start-up is theirs. Bit off bottom, no flow (their model has no hydraulics).
operation:
  mode: rotating_off_bottom
  surface_rpm: 40
  flow_rate: 0
  ramp_time: 2

simulation:
  duration: 120
  # Their grid: 1000 cells of 2.5 m. 10 m segments (250 here): 5 m changes the bit speed
  # of the narrowed-band comparison by < 0.5 rpm and its period by < 0.01 s; the kinks
  # need segment ends at the 10 m marks, which 2270 m / 10 m gives.
  segment_length: 10
  # Their damping: kt = 50 enters torsionalWaveStep as dt_inner * kt * (alpha + beta)
  # inside a source that is multiplied by dt_inner again, so the string's angular
  # velocity decays at 2 kt dt_inner = 2 x 50 x (0.01/12) = 0.0833 1/s (dt_inner depends
  # on their grid and step). As a torque per metre that is 0.0833 x inertia per metre:
  # 0.0149 N m s/rad per m on the pipe, 0.338 on the collars. drillsim has one value per
  # metre for the whole string: 0.087 gives the first torsional mode (8.3 s, BHA-
  # dominated) their decay rate, sum(c' L phi^2) = 0.0833 sum(J phi^2) over that mode's
  # shape phi. It over-damps the pipe-dominated higher modes (their equivalent ~0.016)
  # and adds 0.106 kN m s/rad of viscous torque to theirs (0.112): the surface torque
  # runs about 0.44 kN m above theirs at 40 rpm. (0.0446 keeps their total viscous
  # torque instead, but the first mode then decays at half their rate.)
  torsional_damping_per_length: 0.087
  # Their upwind scheme has no material damping (its numerical diffusion, c dx (1 - CFL)
  # / 2 = 250 m2/s, damps the first modes by less than 1e-3 1/s).
  material_damping_ratio: 0.0
  internal_mud_inertia: false
