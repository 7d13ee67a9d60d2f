"""Indices into the paper's 16-coordinate vectors, shared by the modules of :mod:`tripod.paper`.

The order is the paper's q_1..q_16 (:data:`tripod.paper.geometry.COORDINATES`):
delta_1..3, phi_1..3, x_M, y_M, z_M, gamma, psi, alpha, beta, l_1..3 (indices 0..15).
"""

from __future__ import annotations

__all__ = ["AL", "BE", "DEL", "G", "L", "PHI", "PSI", "X", "Y", "Z"]

DEL = slice(0, 3)      # delta_1..3
PHI = slice(3, 6)      # phi_1..3
X, Y, Z, G, PSI, AL, BE = 6, 7, 8, 9, 10, 11, 12   # x_M, y_M, z_M, gamma, psi, alpha, beta
L = slice(13, 16)      # l_1..3
