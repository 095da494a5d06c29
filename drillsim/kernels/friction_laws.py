"""Codes of the wall-friction laws, one per segment (`SegmentBundle.friction_law`).

Plain floats, so that they can sit in a float64 parameter row and be compared inside a
jitted kernel. The plan chooses a law per wellbore section (`wellbore[i].friction.law`,
docs/theory/friction.md section 11); `drillsim.params` writes the code of each
segment's section. No numba code here: the kernels that implement the laws import
these names.
"""

# the self-contained stick-slip element of MODEL.md 1.2/1.3 (today's law)
FRICTION_LAW_ELEMENT = 0.0
# Stribeck sliding: mu(v) = mu_k + (mu_s - mu_k) exp(-(|v| / v_s)^delta)
FRICTION_LAW_STRIBECK = 1.0
# threshold (Karnopp-like): holds up to mu_s N below v_t, mu_k N above it
FRICTION_LAW_THRESHOLD = 2.0
