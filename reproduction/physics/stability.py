"""Critical stretches and the marginal stability threshold along loading paths (Section 4.2).

A loading path is data: the wall, the material, which load is held fixed and the stretch interval it sweeps.
Pressure control holds V̄ and sweeps λ_i from the pressure-free state λ_i^V downwards (compression, P̄ < 0) or
upwards (extension, P̄ > 0, through the snap-through); voltage control holds P̄ and sweeps λ_i upwards from the
voltage-free state while a real V̄ holds it.  For each mode m the first sign change of the impedance
bifurcation function (`reproduction.physics.impedance.bifurcation_terms`) along the path is bracketed on a grid and
refined by Chandrupatla's bracketing method (vectorised over paths) to `xtol`.  The marginal threshold is the
first of these along the path over all modes searched.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from reproduction.errors import ConvergenceError, InputError
from reproduction.physics import impedance, radial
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


@dataclass(frozen=True)
class LoadingPath:
    """λ_i from `start` to `end` with V̄ fixed (control "P") or P̄ fixed (control "V")."""

    geometry: Geometry
    material: Material
    control: str
    fixed: float
    start: float
    end: float
    quadrature: int = radial.DEFAULT_QUADRATURE  # Gauss points per layer of the radial solution

    @property
    def side(self) -> str:
        return "compression" if self.end < self.start else "extension"

    def loads(self, lambda_i):
        """(P̄, V̄) along the path at the inner stretches lambda_i."""
        lam = np.asarray(lambda_i, float)
        if self.control == "P":
            return (radial.pressure(lam, self.fixed, self.geometry, self.material, self.quadrature),
                    np.full(lam.shape, self.fixed))
        P_mech, c = radial.pressure_terms(lam, self.geometry, self.material, self.quadrature)
        V2 = (P_mech - self.fixed) / c
        # the path starts where V̄ = 0: rounding may leave V̄² a hair below zero there
        if np.any(V2 < -1e-12 * np.maximum(1.0, np.abs(P_mech) / c)):
            raise InputError(f"no real voltage holds lambda_i = {lam} at P̄ = {self.fixed}: the path ends before")
        return np.full(lam.shape, self.fixed), np.sqrt(np.maximum(V2, 0.0))

    def states(self, lambda_i) -> impedance.WallStates:
        _, V = self.loads(lambda_i)
        return impedance.wall_states(lambda_i, V, self.geometry, self.material, self.quadrature)


def path_window(geometry: Geometry, material: Material, lambda_range=None) -> tuple[float, float]:
    """The λ_i interval of the stability paths: the material's range at LOCKING_FRACTION of its Gent
    extensibility, within `lambda_range`."""
    locked = dataclasses.replace(material, Gd=LOCKING_FRACTION * material.Gd, Ge=LOCKING_FRACTION * material.Ge)
    return radial.stretch_range(geometry, locked, lambda_range)


def loading_path(geometry: Geometry, material: Material, control: str, fixed: float, side: str,
                 lambda_range: tuple[float, float] | None = None,
                 quadrature: int = radial.DEFAULT_QUADRATURE) -> LoadingPath:
    """The path of the paper's figures: control "P" (fixed V̄ = `fixed`, side compression or extension) or
    control "V" (fixed P̄ = `fixed`, extension only), within `lambda_range` if given (the scene's bounds)."""
    lo, hi = path_window(geometry, material, lambda_range)
    n = quadrature
    if control == "P":
        # the pressure-free state: the natural state without voltage, else the first equilibrium at P̄ = 0
        start = 1.0 if fixed == 0.0 else radial.stretch_under_voltage(fixed, geometry, material, n)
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
        roots = radial.equilibria(fixed, 0.0, geometry, material, n=n)
        start = float(roots[0])
        # a real voltage holds λ_i only while the elastic pressure exceeds P̄: up to the next V̄ = 0 state
        stop = float(roots[1]) if roots.size > 1 else hi
        end = stop - END_MARGIN * (stop - start)
    else:
        raise InputError(f"control {control!r} must be P (fixed V̄) or V (fixed P̄)")
    if not lo < start < hi:
        raise InputError(f"the path starts at lambda_i = {start:.6g}, outside the stretch range ({lo:.6g}, {hi:.6g})")
    return LoadingPath(geometry, material, control, float(fixed), start, float(end), n)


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


def path_terms(paths, which, lambdas, modes, electrical: str = "grounded-interface",
               steps_per_decay: float = impedance.STEPS_PER_DECAY):
    """(sign, log|g|) of the bifurcation function (`impedance.bifurcation_terms`) of mode modes[k] at
    λ_i = lambdas[k] on the path paths[which[k]], for arrays which, lambdas, modes that broadcast together (any
    shape).  The states of one path are built in one call, and the paths of one material and kind of wall share
    one batch over all their modes and stretches."""
    which, lambdas, modes = np.broadcast_arrays(np.asarray(which, int), np.asarray(lambdas, float), np.asarray(modes))
    shape = which.shape
    which, lambdas, modes = which.ravel(), lambdas.ravel(), modes.ravel()
    sign, log_abs = np.empty(which.size), np.empty(which.size)
    groups: dict = {}
    for j in np.unique(which):
        p = paths[j]
        groups.setdefault((p.material, p.geometry.has_de_layer, p.geometry.has_elastic_layer), []).append(j)
    for members_of in groups.values():
        members = [np.nonzero(which == j)[0] for j in members_of]
        states = impedance.concatenate([paths[j].states(lambdas[k]) for j, k in zip(members_of, members)])
        k = np.concatenate(members)
        sign[k], log_abs[k] = impedance.bifurcation_terms(states, modes[k], electrical, steps_per_decay)
    return sign.reshape(shape), log_abs.reshape(shape)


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


#: Modes searched together in one batch by `first_root_table` (progress is reported after each group).
MODE_GROUP = 12


def first_root_table(paths: list[LoadingPath], modes, electrical: str = "grounded-interface",
                     scan_points: int = SCAN_POINTS, xtol: float = 1e-10,
                     steps_per_decay: float = impedance.STEPS_PER_DECAY) -> np.ndarray:
    """λ_i^c(m) of every mode on every path, (len(paths), len(modes)): the first sign change of the bifurcation
    function after the path's start, refined to xtol; NaN where the mode does not bifurcate on the path.  All
    (path, mode) pairs are searched together: one batch per grid and per step of the refinement.

    A sign change where |g| does not drop below its values at the bracket ends is a jump, not a root (the
    entire function g of `impedance.bifurcation_terms` has none; it would be a numerical failure): the search
    moves on past it.
    """
    modes = np.asarray(modes, int).ravel()
    frac = np.linspace(0.0, 1.0, scan_count(max(abs(p.end - p.start) for p in paths), scan_points))
    path_of = np.repeat(np.arange(len(paths)), modes.size)         # the (path, mode) pairs, path-major
    mode_of = np.tile(modes, len(paths))
    grids = np.array([p.start + (p.end - p.start) * frac for p in paths])[path_of]
    sign, log_abs = path_terms(paths, path_of[:, None], grids, mode_of[:, None], electrical, steps_per_decay)
    change = sign[:, :-1] * sign[:, 1:] <= 0.0
    out = np.full(path_of.size, np.nan)
    first_cell = np.zeros(path_of.size, int)
    pending = np.arange(path_of.size)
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

        def f(idx, x, pending=pending, scale=scale):
            s, la = path_terms(paths, path_of[pending[idx]], x, mode_of[pending[idx]], electrical, steps_per_decay)
            return s * np.exp(la - scale[idx])

        root = chandrupatla(f, grids[pending, k], grids[pending, k + 1], fa, fb, xtol)
        genuine = np.abs(f(np.arange(pending.size), root)) <= np.minimum(np.abs(fa), np.abs(fb))
        out[pending[genuine]] = root[genuine]
        first_cell[pending] = k + 1
        pending = pending[~genuine]
    return out.reshape(len(paths), modes.size)


def first_roots(paths: list[LoadingPath], m: int, electrical: str = "grounded-interface",
                scan_points: int = SCAN_POINTS, xtol: float = 1e-10,
                steps_per_decay: float = impedance.STEPS_PER_DECAY) -> np.ndarray:
    """λ_i^c(m) of one mode on each path (`first_root_table`)."""
    return first_root_table(paths, [m], electrical, scan_points, xtol, steps_per_decay)[:, 0]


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
                    scan_points: int = SCAN_POINTS, xtol: float = 1e-10, progress=None,
                    steps_per_decay: float = impedance.STEPS_PER_DECAY) -> list[CriticalPoint]:
    """The first bifurcation of each mode along one path, with its loads; `progress(note)` after each mode."""
    modes = [int(m) for m in modes]
    table, _ = marginal_sweep([path], modes, electrical, scan_points, xtol,
                              None if progress is None else (lambda m: progress(f"m={m}")), steps_per_decay)
    return [critical_point(path, m, float(root)) for m, root in zip(modes, table[0])]


def first_reached(points: list[CriticalPoint], path: LoadingPath) -> CriticalPoint | None:
    """The threshold: the first of `points` reached along the path (None if no mode bifurcates)."""
    found = [p for p in points if p.found]
    if not found:
        return None
    distance = lambda p: abs(p.lambda_i - path.start)
    return min(found, key=distance)


def marginal_sweep(paths: list[LoadingPath], modes, electrical: str = "grounded-interface",
                   scan_points: int = SCAN_POINTS, xtol: float = 1e-10, progress=None,
                   steps_per_decay: float = impedance.STEPS_PER_DECAY):
    """λ_i^c(m) for every path and mode, (len(paths), len(modes)), batched over the paths and over groups of
    MODE_GROUP modes (the Fig. 4 and Fig. 6 sweeps), and the index of the critical mode per path (-1 where none
    bifurcates).  `progress(m)`, if given, is called for each mode once its group is done."""
    modes = [int(m) for m in modes]
    columns = []
    for i in range(0, len(modes), MODE_GROUP):
        group = modes[i:i + MODE_GROUP]
        columns.append(first_root_table(paths, group, electrical, scan_points, xtol, steps_per_decay))
        for m in group if progress is not None else ():
            progress(m)
    table = np.concatenate(columns, axis=1)
    start = np.array([p.start for p in paths])[:, None]
    distance = np.where(np.isnan(table), np.inf, np.abs(table - start))
    critical = np.where(np.isfinite(distance).any(axis=1), np.argmin(distance, axis=1), -1)
    return table, critical
