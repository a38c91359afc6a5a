"""Studies made of many finite-element computations: the post-buckling branches (`postbuckling`, Section 5.3) and
which branch the 3D balloon takes (`which_branch`).  The impedance threshold they start from is their caller's."""
