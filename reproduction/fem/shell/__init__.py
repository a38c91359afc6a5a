"""The 3D finite-element model of the whole shell, on MPI."""
