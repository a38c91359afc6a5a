"""What Section 4 needs from the impedance solver beyond single thresholds: buckled mode shapes, the first
bifurcation over the modes the paper did not search, and the necking margin and critical coating of Fig. 7.

Mode shape (eq. `incremental-solution`): at a root of the bifurcation function the interface matrix
Z^e(r_m) - Z^d(r_m) has a null vector u = U(r_m).  In each layer U is carried from r_m back to the layer's start by
the same RK4 propagators Φ and impedances Z_j that the solver uses (U_{j+1} = (Φ11 + Φ12 Z_j) U_j, solved
backwards step by step), so the shape is the solver's own eigenvector, not a second computation.  For m = 1 the
rigid translation (1, √2, 0) is removed (the deflated null vector is taken on its complement).

Higher modes: the paper searches m = 1..11.  `first_over_more_modes` checks whether a mode beyond those bifurcates
before the threshold found with them, by searching each further mode on the part of the path between its start
and that threshold.

Necking (Fig. 7, right): along the voltage-controlled path at fixed P̄ the m = 1 bifurcation function F changes
sign at the necking thresholds; as the coating thickens the two roots (onset and end of necking) approach and
merge.  `necking_margin` is the largest F along the path (positive exactly when necking occurs: F < 0 on the stable
part of the path), and `critical_coating` solves necking_margin(t^e) = 0 for the critical t^e.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre

from reproduction import impedance, stability, stroh
from reproduction.scene import Geometry, Material


@dataclass(frozen=True)
class ModeShape:
    """U_r(r), U_θ(r) of one critical mode on the current radii of each layer, normalised to max |U| = 1."""

    m: int
    r: dict          # layer -> current radii (ascending)
    U_r: dict
    U_theta: dict
    r_i: float
    r_m: float
    r_o: float

    def displacement(self, layer: str, theta):
        """(r, u_r, u_θ) on the grid radii × theta: u_r = U_r P_m(cos θ), u_θ = (U_θ/M) dP_m(cos θ)/dθ."""
        theta = np.asarray(theta, float)
        Pm = legendre.Legendre.basis(self.m)
        M = float(stroh.legendre_factor(self.m))
        c = np.cos(theta)
        dP = -np.sin(theta) * Pm.deriv()(c)
        ur = self.U_r[layer][:, None] * Pm(c)[None, :]
        ut = (self.U_theta[layer][:, None] / M) * dP[None, :] if M > 0 else np.zeros_like(ur)
        return self.r[layer], ur, ut

    def surface_ratio(self) -> float:
        """|U_r(r_o)| / |U_r(r_i)|: small for a wrinkle confined to the inner face, about 1 when the whole wall
        buckles."""
        outer = self.U_r["elastic"][-1] if "elastic" in self.U_r else self.U_r["de"][-1]
        inner = self.U_r["de"][0] if "de" in self.U_r else self.U_r["elastic"][0]
        return float(abs(outer) / abs(inner))


def mode_shape(path: stability.LoadingPath, lambda_i: float, m: int,
               electrical: str = "grounded-interface") -> ModeShape:
    """The buckled shape of mode m >= 1 at the critical stretch lambda_i on `path`."""
    states = path.states(np.array([lambda_i]))
    layers, _ = impedance.wall_mode(states, int(m), electrical)
    r = {k_: v[0] for k_, v in layers.items()}
    Ur = {k_: v[1][:, 0] for k_, v in layers.items()}
    Ut = {k_: v[1][:, 1] for k_, v in layers.items()}
    scale = max(np.max(np.hypot(Ur[k_], Ut[k_])) for k_ in Ur)
    sign = np.sign(Ur[next(iter(Ur))][0]) or 1.0
    norm = lambda d: {k_: v * sign / scale for k_, v in d.items()}
    return ModeShape(int(m), r, norm(Ur), norm(Ut), float(states.r_i[0]), float(states.r_m[0]),
                     float(states.r_o[0]))


def first_over_more_modes(paths, thresholds, modes, electrical: str = "grounded-interface", scan_points: int = 9,
                          xtol: float = 1e-10):
    """For each path, the first bifurcation among `modes` between the path's start and `thresholds` (the
    threshold found with fewer modes): (lambda_i, m) arrays, NaN and -1 where none of `modes` comes earlier.

    Modes are ranked on roots located to 1e-6; the winner is then refined to `xtol`."""
    lam = np.full(len(paths), np.nan)
    which = np.full(len(paths), -1)
    short = [dataclasses.replace(p, end=float(t) if np.isfinite(t) else p.end) for p, t in zip(paths, thresholds)]
    for m in modes:
        roots = stability.first_roots(short, int(m), electrical, scan_points, xtol=1e-6)
        for j, root in enumerate(roots):
            if np.isfinite(root) and (np.isnan(lam[j]) or abs(root - short[j].start) < abs(lam[j] - short[j].start)):
                lam[j], which[j] = root, int(m)
    for j in np.nonzero(which >= 0)[0]:
        p = short[j]
        beyond = lam[j] + 1e-5 * np.sign(p.end - p.start)
        tight = dataclasses.replace(p, end=float(beyond))
        refined = stability.first_roots([tight], int(which[j]), electrical, 2 * scan_points + 1, xtol)[0]
        # a batch's step count follows its thickest state, so the rough root may sit a hair beyond the margin
        if np.isfinite(refined):
            lam[j] = refined
    return lam, which


PAPER_MODES = tuple(range(1, 12))
MORE_MODES = tuple(range(12, 61))


def thresholds(paths, electrical: str = "grounded-interface", paper_modes=PAPER_MODES, more_modes=MORE_MODES):
    """The marginal threshold on each path over the paper's modes 1..11 and over modes up to 60.

    Returns (table, paper, overall): table (paths, paper modes) of λ_i^c(m); paper and overall lists of
    stability.CriticalPoint (None where nothing bifurcates), overall differing from paper only where a mode
    beyond 11 comes first.
    """
    table, critical = stability.marginal_sweep(paths, paper_modes, electrical)
    paper = [None if k < 0 else stability.critical_point(p, paper_modes[k], table[j, k])
             for j, (p, k) in enumerate(zip(paths, critical))]
    ends = [p.end if c is None else c.lambda_i for p, c in zip(paths, paper)]
    lam, which = first_over_more_modes(paths, ends, more_modes, electrical)
    overall = [c if w < 0 else stability.critical_point(p, w, l) for p, c, l, w in zip(paths, paper, lam, which)]
    return table, paper, overall


def necking_margin(te: float, td: float, mu_ratio: float, P: float, electrical: str,
                   gent: float = 97.2, samples: int = 81) -> float:
    """The largest value along the voltage-controlled path at P̄ of the m = 1 bifurcation function scaled to -1 at
    the path's start (> 0: a necking interval exists; < 0: no m = 1 bifurcation on the path)."""
    from scipy.optimize import minimize_scalar

    path = stability.loading_path(Geometry(td, te), Material(mu_ratio=mu_ratio, Gd=gent, Ge=gent), "V", P, "extension")
    F = lambda lam: impedance.bifurcation_function(path.states(np.atleast_1d(lam)), 1, electrical)
    grid = np.linspace(path.start, path.end, samples)
    values = F(grid)
    scale = -values[0]
    values = values / scale
    k = int(np.argmax(values[1:])) + 1
    best = minimize_scalar(lambda x: -F(x)[0] / scale, bounds=(grid[k - 1], grid[min(k + 1, samples - 1)]),
                           method="bounded", options={"xatol": 1e-7})
    return float(max(values[k], -best.fun))


def critical_coating(td: float, mu_ratio: float, P: float, electrical: str, bracket=(0.9, 0.9995),
                     xtol: float = 1e-4) -> float:
    """The t^e at which necking appears (necking_margin = 0) in `bracket`; NaN if the margin keeps one sign."""
    from scipy.optimize import brentq

    g = lambda te: necking_margin(te, td, mu_ratio, P, electrical)
    a, b = g(bracket[0]), g(bracket[1])
    if a * b > 0:
        return float("nan")
    return float(brentq(g, *bracket, xtol=xtol))
