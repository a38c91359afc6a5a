"""The axisymmetric finite-element model of the balloon (Section 5)."""
