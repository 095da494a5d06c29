"""Integrators as strategies: each produces chunks of output samples for the writer.

`fixed`: the jitted symplectic-Euler loop with local implicit contacts (default).
`implicit`: trapezoidal chains by tridiagonal solves, O(N) per step, for fine meshes.
`lsoda`: scipy's LSODA on the smooth right-hand side, banded Jacobian (verification).
"""
