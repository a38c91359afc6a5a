"""Critical stretches and the marginal stability threshold along loading paths (Section 4.2).

A loading path is data: the wall, the material, which load is held fixed and the stretch interval it sweeps.
Pressure control holds V̄ and sweeps λ_i from the pressure-free state λ_i^V downwards (compression, P̄ < 0) or
upwards (extension, P̄ > 0, through the snap-through); voltage control holds P̄ and sweeps λ_i upwards from the
voltage-free state while a real V̄ holds it.  For each mode m the first sign change of the impedance
bifurcation function (`reproduction.impedance.bifurcation_terms`) along the path is bracketed on a grid and
refined by Chandrupatla's bracketing method (vectorised over paths) to `xtol`.  The marginal threshold is the
first of these along the path over all modes searched.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from reproduction import impedance, radial
from reproduction.errors import ConvergenceError, InputError
from reproduction.scene import Geometry, Material

#: Grid used to bracket the first root of each mode: at least SCAN_POINTS points per path and a spacing in λ_i
#: of at most SCAN_SPACING (an unstable window narrower than the spacing can be missed).
SCAN_POINTS = 25
SCAN_SPACING = 0.04
#: Paths stop where the most strained fibre uses this fraction of its Gent extensibility, I_1 - 3 = 0.9 G (the
#: Gent factor is then 10; closer to locking the stiffness diverges at r_i and the fixed-step integration
#: loses accuracy), or at the foundation's bounds for a neo-Hookean material, and this far (relative to the
#: interval) inside them or before the end of real V̄ on a voltage-controlled path.
LOCKING_FRACTION = 0.9
END_MARGIN = 1e-3
#: Batch size of one call of the bifurcation function (bounds the memory of the propagators).
BATCH = 2048


@dataclass(frozen=True)
class LoadingPath:
    """λ_i from `start` to `end` with V̄ fixed (control "P") or P̄ fixed (control "V")."""

    geometry: Geometry
    material: Material
    control: str
    fixed: float
    start: float
    end: float

    @property
    def side(self) -> str:
        return "compression" if self.end < self.start else "extension"

    def loads(self, lambda_i):
        """(P̄, V̄) along the path at the inner stretches lambda_i."""
        lam = np.asarray(lambda_i, float)
        if self.control == "P":
            return radial.pressure(lam, self.fixed, self.geometry, self.material), np.full(lam.shape, self.fixed)
        P_mech, c = radial.pressure_terms(lam, self.geometry, self.material)
        V2 = (P_mech - self.fixed) / c
        # the path starts where V̄ = 0: rounding may leave V̄² a hair below zero there
        if np.any(V2 < -1e-12 * np.maximum(1.0, np.abs(P_mech) / c)):
            raise InputError(f"no real voltage holds lambda_i = {lam} at P̄ = {self.fixed}: the path ends before")
        return np.full(lam.shape, self.fixed), np.sqrt(np.maximum(V2, 0.0))

    def states(self, lambda_i) -> impedance.WallStates:
        _, V = self.loads(lambda_i)
        return impedance.wall_states(lambda_i, V, self.geometry, self.material)


def loading_path(geometry: Geometry, material: Material, control: str, fixed: float, side: str) -> LoadingPath:
    """The path of the paper's figures: control "P" (fixed V̄ = `fixed`, side compression or extension) or
    control "V" (fixed P̄ = `fixed`, extension only)."""
    lo, hi = radial.stretch_range(geometry, dataclasses.replace(material, Gd=LOCKING_FRACTION * material.Gd,
                                                                Ge=LOCKING_FRACTION * material.Ge))
    if control == "P":
        # the pressure-free state: the natural state without voltage, else the first equilibrium at P̄ = 0
        start = 1.0 if fixed == 0.0 else float(radial.equilibria(0.0, fixed, geometry, material)[0])
        if side == "compression":
            end = lo + END_MARGIN * (start - lo)
        elif side == "extension":
            end = hi - END_MARGIN * (hi - start)
        else:
            raise InputError(f"side {side!r} must be compression or extension")
    elif control == "V":
        if side != "extension":
            raise InputError("a voltage-controlled path only inflates: side must be extension")
        if not geometry.has_de_layer:
            raise InputError("an elastic monolayer (t^d = 1) cannot be loaded by a voltage")
        roots = radial.equilibria(fixed, 0.0, geometry, material)
        start = float(roots[0])
        # a real voltage holds λ_i only while the elastic pressure exceeds P̄: up to the next V̄ = 0 state
        stop = float(roots[1]) if roots.size > 1 else hi
        end = stop - END_MARGIN * (stop - start)
    else:
        raise InputError(f"control {control!r} must be P (fixed V̄) or V (fixed P̄)")
    return LoadingPath(geometry, material, control, float(fixed), start, float(end))


@dataclass(frozen=True)
class CriticalPoint:
    """The first bifurcation of mode m along a path (lambda_i is NaN if the mode never bifurcates)."""

    m: int
    lambda_i: float
    P: float
    V: float

    @property
    def found(self) -> bool:
        return not math.isnan(self.lambda_i)

    def to_dict(self) -> dict:
        return {"m": self.m, "lambda_i": self.lambda_i, "P": self.P, "V": self.V}


def critical_point(path: LoadingPath, m: int, lambda_i: float) -> CriticalPoint:
    """Mode m bifurcating at lambda_i on `path` (NaN: it does not), with the loads there."""
    if math.isnan(lambda_i):
        return CriticalPoint(int(m), math.nan, math.nan, math.nan)
    P, V = path.loads(np.array([lambda_i]))
    return CriticalPoint(int(m), float(lambda_i), float(P[0]), float(V[0]))


def scan_count(length: float, scan_points: int) -> int:
    """Points of the grid that brackets roots on a path of this length in λ_i: at least scan_points, spaced by
    at most SCAN_SPACING."""
    return max(scan_points, int(np.ceil(length / SCAN_SPACING)) + 1)


def _evaluate(paths, lambdas, m, electrical):
    """(sign, log|g|) of the bifurcation function of mode m at lambdas[j] (any shape after the path axis) on
    paths[j] (`impedance.bifurcation_terms`)."""
    lambdas = np.asarray(lambdas, float)
    flat = lambdas.reshape(len(paths), -1)
    batches = [p.states(row) for p, row in zip(paths, flat)]
    states = impedance.concatenate(batches)
    # a batch shares its step count (set by its thickest and stiffest wall, impedance.stiffness_factor): group
    # walls of similar thickness and stiffness (hoop stretch cubed, Gent factor of the most strained fibre), so
    # that the stiff states near the end of a path do not multiply the steps of all the others (Fig. 4 sweep:
    # 17 s instead of 6 s CPU without this grouping)
    thickness_class = np.ceil(4.0 * np.log2(np.log(states.r_o / states.r_i)))
    mat, lam_i, lam_m = states.material, states.r_i / states.R_i, states.r_m / states.R_m
    stiffness = np.maximum(lam_i**3, radial.gent_stiffening(lam_i, mat.Gd) if states.has_de_layer else 1.0)
    if states.has_elastic_layer:
        stiffness = np.maximum(stiffness, radial.gent_stiffening(lam_m, mat.Ge))
    stiffness_class = np.ceil(2.0 * np.log2(np.maximum(stiffness, 1.0)))
    sign, log_abs = np.empty(states.size), np.empty(states.size)
    for cls in np.unique(np.stack([thickness_class, stiffness_class], axis=1), axis=0):
        members = np.nonzero((thickness_class == cls[0]) & (stiffness_class == cls[1]))[0]
        for i in range(0, members.size, BATCH):
            chunk = members[i:i + BATCH]
            sign[chunk], log_abs[chunk] = impedance.bifurcation_terms(states.take(chunk), m, electrical)
    return sign.reshape(lambdas.shape), log_abs.reshape(lambdas.shape)


def chandrupatla(f, a, b, fa, fb, xtol, maxiter=200):
    """Roots of f on the brackets [a, b] (arrays, f(a) f(b) < 0) by Chandrupatla's method, vectorised.

    f(index, x) evaluates the members `index` at x.  Converges when the bracket is below 2 xtol.
    """
    a, b, fa, fb = (np.array(v, float) for v in (a, b, fa, fb))
    if np.any(np.sign(fa) * np.sign(fb) > 0):
        raise InputError("chandrupatla: every bracket needs a sign change")
    c, fc = a.copy(), fa.copy()
    # convention of the method: a is the newest point, b the one on the other side of the root
    a, b, fa, fb = b, a, fb, fa
    t = np.full(a.shape, 0.5)
    active = np.ones(a.shape, bool)
    root = np.where(np.abs(fa) < np.abs(fb), a, b)
    for _ in range(maxiter):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            return root
        xt = a[idx] + t[idx] * (b[idx] - a[idx])
        ft = f(idx, xt)
        same = np.sign(ft) == np.sign(fa[idx])
        c[idx] = np.where(same, a[idx], b[idx])
        fc[idx] = np.where(same, fa[idx], fb[idx])
        b[idx] = np.where(same, b[idx], a[idx])
        fb[idx] = np.where(same, fb[idx], fa[idx])
        a[idx], fa[idx] = xt, ft
        smaller = np.abs(fa[idx]) < np.abs(fb[idx])
        root[idx] = np.where(smaller, a[idx], b[idx])
        fm = np.where(smaller, fa[idx], fb[idx])
        tol = 4.0 * np.finfo(float).eps * np.abs(root[idx]) + xtol
        with np.errstate(divide="ignore", invalid="ignore"):
            tlim = tol / np.abs(b[idx] - c[idx])
            xi = (a[idx] - b[idx]) / (c[idx] - b[idx])
            phi = (fa[idx] - fb[idx]) / (fc[idx] - fb[idx])
            inverse_quadratic = (fa[idx] / (fb[idx] - fa[idx]) * fc[idx] / (fb[idx] - fc[idx])
                                 + (c[idx] - a[idx]) / (b[idx] - a[idx]) * fa[idx] / (fc[idx] - fa[idx])
                                 * fb[idx] / (fc[idx] - fb[idx]))
        done = (fm == 0.0) | (tlim > 0.5)
        trusted = (phi**2 < xi) & ((1.0 - phi)**2 < 1.0 - xi)
        tt = np.where(trusted, inverse_quadratic, 0.5)
        t[idx] = np.clip(np.nan_to_num(tt, nan=0.5), np.minimum(tlim, 0.5), 1.0 - np.minimum(tlim, 0.5))
        active[idx[done]] = False
    raise ConvergenceError(f"chandrupatla: {int(active.sum())} bracket(s) not below {xtol} after {maxiter} steps")


def first_roots(paths: list[LoadingPath], m: int, electrical: str = "grounded-interface",
                scan_points: int = SCAN_POINTS, xtol: float = 1e-10) -> np.ndarray:
    """λ_i^c(m) on each path: the first sign change of the bifurcation function after the path's start,
    refined to xtol; NaN where the mode does not bifurcate on the path.

    A sign change where |g| does not drop below its values at the bracket ends is a jump, not a root (the
    entire function g of `impedance.bifurcation_terms` has none; it would be a numerical failure): the search
    moves on past it.
    """
    frac = np.linspace(0.0, 1.0, scan_count(max(abs(p.end - p.start) for p in paths), scan_points))
    grids = np.array([p.start + (p.end - p.start) * frac for p in paths])
    sign, log_abs = _evaluate(paths, grids, m, electrical)
    change = sign[:, :-1] * sign[:, 1:] <= 0.0
    out = np.full(len(paths), np.nan)
    first_cell = np.zeros(len(paths), int)
    pending = np.arange(len(paths))
    while pending.size:
        cells = change[pending] & (np.arange(change.shape[1]) >= first_cell[pending, None])
        pending, cells = pending[cells.any(axis=1)], cells[cells.any(axis=1)]
        if not pending.size:
            break
        k = np.argmax(cells, axis=1)
        # g scaled by its size at the bracket ends, so that it stays finite at any m
        scale = np.maximum(log_abs[pending, k], log_abs[pending, k + 1])
        fa = sign[pending, k] * np.exp(log_abs[pending, k] - scale)
        fb = sign[pending, k + 1] * np.exp(log_abs[pending, k + 1] - scale)
        chosen = [paths[j] for j in pending]

        def f(idx, x):
            s, la = _evaluate([chosen[i] for i in idx], x[:, None], m, electrical)
            return s[:, 0] * np.exp(la[:, 0] - scale[idx])

        root = chandrupatla(f, grids[pending, k], grids[pending, k + 1], fa, fb, xtol)
        genuine = np.abs(f(np.arange(pending.size), root)) <= np.minimum(np.abs(fa), np.abs(fb))
        out[pending[genuine]] = root[genuine]
        first_cell[pending] = k + 1
        pending = pending[~genuine]
    return out


def surface_threshold(path: LoadingPath, scan_points: int = SCAN_POINTS, xtol: float = 1e-10) -> CriticalPoint:
    """The m -> ∞ limit along the path: the first λ_i at which the half-space at the inner face bifurcates
    (`impedance.surface_bifurcation_function`); m is reported as 0 and λ_i as NaN if it never does.  When the
    threshold over the modes searched sits at the largest mode, this is where higher modes converge."""
    grid = np.linspace(path.start, path.end, scan_count(abs(path.end - path.start), scan_points))
    f = lambda x: impedance.surface_bifurcation_function(path.states(np.atleast_1d(x)))
    values = f(grid)
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) <= 0.0)[0]:
        root = float(chandrupatla(lambda idx, x: f(x), grid[k:k + 1], grid[k + 1:k + 2], values[k:k + 1],
                                  values[k + 1:k + 2], xtol)[0])
        if abs(f(root)[0]) <= min(abs(values[k]), abs(values[k + 1])):     # a root, not a pole of Ẑ
            return critical_point(path, 0, root)
    return critical_point(path, 0, math.nan)


def critical_points(path: LoadingPath, modes, electrical: str = "grounded-interface",
                    scan_points: int = SCAN_POINTS, xtol: float = 1e-10, progress=None) -> list[CriticalPoint]:
    """The first bifurcation of each mode along one path, with its loads; `progress(note)` after each mode."""
    out = []
    for m in modes:
        out.append(critical_point(path, m, float(first_roots([path], int(m), electrical, scan_points, xtol)[0])))
        if progress is not None:
            progress(f"m={m}")
    return out


def scene_stability(scene, progress=None) -> dict:
    """Linear stability of a scene (its loading, `scene.stability` settings): for each side of the path, the
    first root of every mode and the threshold.  Pressure control with side "both" gives both sides; voltage
    control only inflates."""
    loading, settings = scene.loading, scene.stability
    fixed = loading.V if loading.control == "P" else loading.P
    if loading.control == "V":
        sides = ("extension",)
    else:
        sides = ("compression", "extension") if settings.side == "both" else (settings.side,)
    out = {}
    for side in sides:
        path = loading_path(scene.geometry, scene.material, loading.control, fixed, side)
        points = critical_points(path, settings.modes, settings.electrical, xtol=settings.rtol, progress=progress)
        out[side] = {"path": path, "modes": points, "critical": marginal(points, path)}
    return out


def marginal(points: list[CriticalPoint], path: LoadingPath) -> CriticalPoint | None:
    """The threshold: the first of `points` reached along the path (None if no mode bifurcates)."""
    found = [p for p in points if p.found]
    if not found:
        return None
    distance = lambda p: abs(p.lambda_i - path.start)
    return min(found, key=distance)


def marginal_sweep(paths: list[LoadingPath], modes, electrical: str = "grounded-interface",
                   scan_points: int = SCAN_POINTS, xtol: float = 1e-10, progress=None):
    """λ_i^c(m) for every path and mode, (len(paths), len(modes)), batched over the paths (the Fig. 4 and
    Fig. 6 sweeps), and the index of the critical mode per path (-1 where none bifurcates).  `progress(m)`,
    if given, is called after each mode."""
    columns = []
    for m in modes:
        columns.append(first_roots(paths, int(m), electrical, scan_points, xtol))
        if progress is not None:
            progress(m)
    table = np.column_stack(columns)
    start = np.array([p.start for p in paths])[:, None]
    distance = np.where(np.isnan(table), np.inf, np.abs(table - start))
    critical = np.where(np.isfinite(distance).any(axis=1), np.argmin(distance, axis=1), -1)
    return table, critical
