"""Phase boundaries: thresholds traced in a parameter, mode switches and design by root-finding.

`parameters` (a scene parameter as a lens), `family` (the loading paths as one parameter varies and the functions
traced), `trace` (roots continued in a parameter: marginal and limit-point curves, the first-bifurcation envelope),
`codim2` (augmented systems: mode switches, turns, codimension-two curves, Fig. 7's critical coating), `design`."""
