"""Mode codes of the scalar parameters, by name (the kernels never compare a bare literal).

SP holds float64 only, so every code is a float. `drillsim.model` writes them from the
plan's words through the dicts at the end; the kernels compare against the constants
(numba freezes a module-level float as a compile-time constant). A new variant gets a
new constant here and an entry in its dict, and its branch in the one kernel that
switches on it (`drillsim.kernels.assembly`, `drillsim.kernels.drive_law` or
`drillsim.kernels.wall_contact`).
"""

from __future__ import annotations

# SP_BIT_MODEL
BIT_OFF_BOTTOM = 0.0  # no bit-rock contact (off bottom, tripping)
BIT_YIGIT = 1.0  # contact spring + velocity-weakening torque + linear ROP
BIT_SPRING = 2.0  # contact spring only, no cutting torque and no ROP
BIT_DETOURNAY = 3.0  # contact spring + depth-of-cut law of a drag bit

# SP_TD_MODEL
TD_PRESCRIBED = 0.0  # quill speed is a known function of time
TD_INDUCTION = 1.0  # induction motor through a gearbox, quill inertia as a DOF

# SP_TD_CONTROL (induction top drive)
CONTROL_NONE = 0.0  # open-loop V/f on the Kloss curve
CONTROL_PI = 1.0  # speed PI loop with a torque lag
CONTROL_SOFT_TORQUE = 2.0  # PI loop, reference lowered by the filtered surface torque

# SP_COUPLING (wall friction)
COUPLING_RESULTANT = 0.0  # one 2-D element along the resultant sliding velocity
COUPLING_INDEPENDENT = 1.0  # axial and tangential 1-D elements, each with mu N

# SP_NF_AVG (tension in the soft-string normal force)
NF_TENSION_ABOVE = 0.0  # the spring above the node
NF_TENSION_AVERAGE = 1.0  # the mean of the springs above and below

# simulation.buckling (SP_BUCKLING): the contact force of a buckled segment
BUCKLING_NONE = 0.0  # soft-string normal force only
BUCKLING_HELICAL_CONTACT = 1.0  # + Mitchell's helical contact force (kernels/buckling.py)

# SP_BLOCK_MODE (drawworks)
BLOCK_HOLD = 0.0
BLOCK_VELOCITY = 1.0  # constant velocity SP_BLOCK_SPEED after the ramp
BLOCK_AUTODRILLER = 2.0  # PI loop on the surface WOB

# SP_RAMP_SHAPE (set-point changes of a program)
RAMP_SMOOTH = 0.0  # 3 s^2 - 2 s^3, zero slope at both ends (the start-up ramp)
RAMP_LINEAR = 1.0  # straight line: linear interpolation between replayed samples

# SP_MOTOR
MOTOR_NONE = 0.0
MOTOR_PDM = 1.0  # positive-displacement mud motor: the rotor is its own DOF

# plan words -> codes
BIT_MODELS = {"off_bottom": BIT_OFF_BOTTOM, "yigit": BIT_YIGIT, "spring": BIT_SPRING,
              "detournay": BIT_DETOURNAY}
TD_MODELS = {"prescribed": TD_PRESCRIBED, "induction": TD_INDUCTION}
TD_CONTROLS = {"none": CONTROL_NONE, "pi": CONTROL_PI, "soft_torque": CONTROL_SOFT_TORQUE}
COUPLINGS = {"resultant": COUPLING_RESULTANT, "independent": COUPLING_INDEPENDENT}
NF_TENSIONS = {"above": NF_TENSION_ABOVE, "average": NF_TENSION_AVERAGE}
BUCKLINGS = {"none": BUCKLING_NONE, "helical_contact": BUCKLING_HELICAL_CONTACT}
