"""Fully nonlinear axisymmetric finite elements on dolfinx (Section 5), loaded only when a scene asks for them.

Everything specific to one dolfinx version is in `compat.py`."""
