"""The physics of the radially symmetric balloon and its linear stability (Sections 2-4)."""
