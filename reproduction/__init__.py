"""Electroactive dielectric-elastomer balloons: radially symmetric states, linear stability by the
surface impedance matrix method, and fully nonlinear finite elements (dolfinx, loaded on demand).

Dimensionless units throughout, as in the paper: mu^d = 1, epsilon = 1, R_o = 1, so that P = P̄ and the
physical voltage across the DE layer is V̄ (R_m - R_i).
"""

from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import Geometry, Material, Scene
from reproduction.version import __version__

__all__ = ["ConvergenceError", "InputError", "Geometry", "Material", "Scene", "__version__"]
