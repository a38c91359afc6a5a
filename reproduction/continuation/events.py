"""Detection along a branch: test functions (`Event`, BifurcationKit's test functions), their zeros located on
the path (`locate_zero`, `locate_minimum`), and the tracked eigenvalues of J that flag folds and bifurcations.

An `Event` gives labelled scalars at each point (for the balloon the eigenvalue of the tangent nearest zero for
each Legendre mode m); they are recorded as columns "name:label".  A label whose value changes sign between two
accepted points is a *crossing*, located on the path by the Illinois method on the arclength sigma along the
secant of the two points (each evaluation a corrected point on the hyperplane orthogonal to the secant at sigma)
to `Event.tol` in sigma, hence in p (|dp/dsigma| <= 1 in this metric).  A sign change located where |value| stays
large (more than `JUMP` of the bracket's) is a *jump*: the step passed the gap between two sheets of solutions
(the two halves of an imperfect bifurcation).  A label whose magnitude has a local minimum at a point, below
`Event.near_miss` times the largest magnitude it had on the branch, without a sign change, is a *near miss* (an
imperfect bifurcation that the path went round), located at the minimum of |value| between its two neighbours.
Every located event of one run is kept in `Result.located` and in `Event.found`, in the order met along the path
(two crossings within one step are ordered by their sigma).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import minimize_scalar

from reproduction.continuation.branch import Branch, Point
from reproduction.continuation.corrector import bordered_newton
from reproduction.continuation.problem import arclength_norm, unit_vector
from reproduction.continuation.settings import Settings
from reproduction.errors import ConvergenceError

#: A located sign change whose |value| stays above this fraction of the bracket's is a jump, not a zero.
JUMP = 1e-2
#: The finest arclength to which a near miss (a minimum of |f|) is located.
MINIMUM_TOL = 1e-6


@dataclass
class Located:
    """An event located on the path: a `crossing` (the test function is zero there, to the event's tolerance),
    a `jump` (it changes sign without passing zero: the corrected points on either side of the located sigma lie
    on two different sheets of solutions, as at an imperfect bifurcation whose gap the step passed), or a
    `near miss` (the smallest magnitude it reaches between two points).  `index`: the branch point the
    bracket starts from; `sigma`: the arclength from it along the bracket's secant; `turned`: tau_p changed
    sign across the bracket (the path has a limit point of p there); `data`: the problem's observables and the
    event values at the point."""

    event: str
    label: str
    kind: str
    x: np.ndarray
    p: float
    value: float
    index: int
    sigma: float
    turned: bool
    data: dict = field(default_factory=dict)


@dataclass
class Event:
    """A test function along the branch: `values(x, p)` -> {label: value}.  See the module docstring."""

    name: str
    values: Callable[[np.ndarray, float], dict]
    tol: float = 1e-8
    near_miss: float | None = None
    found: list = field(default_factory=list)

    def column(self, label) -> str:
        return f"{self.name}:{label}"

    def of(self, point: Point) -> dict[str, float]:
        """{label: value} recorded at a point (labels as text, as a saved branch reads them back)."""
        head = f"{self.name}:"
        return {k[len(head):]: float(v) for k, v in point.data.items() if k.startswith(head) and v is not None}


# --- what is recorded at each point ---------------------------------------------------------------------
def _measure(problem, x, p, events: Sequence[Event] = ()) -> tuple[dict, np.ndarray | None]:
    data = dict(problem.observables(x, p)) if hasattr(problem, "observables") else {}
    eig = None
    if hasattr(problem, "eigenvalues"):
        eig = np.sort(np.asarray(problem.eigenvalues(x, p), dtype=float))
        data.update({f"eig{k}": float(v) for k, v in enumerate(eig)})
        eig = eig if eig.size else None  # a problem may track none
    for event in events:
        data.update({event.column(k): float(v) for k, v in event.values(x, p).items()})
    return data, eig


def _eigen_verdict(old: np.ndarray | None, new: np.ndarray | None, s: Settings) -> tuple[str, int]:
    """("ok" | "jump" | "crossing", number of eigenvalues that changed sign)."""
    if old is None or new is None or len(old) != len(new):
        return "ok", 0
    crossed = int(abs(np.sum(new < 0) - np.sum(old < 0)))
    if crossed > 1:
        return "jump", crossed
    scale = np.maximum(np.maximum(np.abs(old), np.abs(new)), s.eigen_floor)
    # a crossing eigenvalue passes through zero: compare its change with the larger of the two magnitudes
    if np.any(np.abs(new - old) > s.max_eigen_change * scale) and crossed == 0:
        return "jump", crossed
    return ("crossing" if crossed else "ok"), crossed


def _approaching(old: np.ndarray | None, new: np.ndarray | None) -> bool:
    """The tracked eigenvalue nearest zero came nearer to it."""
    return old is not None and new is not None and len(old) == len(new) and np.min(np.abs(new)) < np.min(np.abs(old))


def _eigenvalues_of(point: Point) -> np.ndarray | None:
    keys = sorted((k for k in point.data if k.startswith("eig") and k[3:].isdigit()), key=lambda k: int(k[3:]))
    return np.array([point.data[k] for k in keys]) if keys else None


def _aim(events: Sequence[Event], last: Point, data: dict, ds: float, s: Settings) -> float:
    """The next step aimed just past the nearest predicted zero of a test function (the values extrapolated
    linearly in arclength from the last two points), and no shorter than `locate_ds`: a crossing is then
    bracketed closely, and crossings of different labels mostly fall in different steps."""
    aim = math.inf
    for event in events:
        old, new = event.of(last), event.of(Point(0.0, None, data))
        for label in set(old) & set(new):
            change = new[label] - old[label]
            if new[label] * change < 0:  # moving towards zero
                aim = min(aim, 1.2 * ds * abs(new[label] / change))
    return max(aim, s.locate_ds)


# --- located events ---------------------------------------------------------------------------------------
def _crossings(problem, s: Settings, a: Point, xa, b: Point, xb, events: Sequence[Event],
               index: int) -> list[tuple[float, Located]]:
    """The sign changes of the test functions between a and b (b may still be a candidate step), located:
    [(sigma from a, Located)]."""
    out = []
    for event in events:
        va, vb = event.of(a), event.of(b)
        for label in sorted(set(va) & set(vb), key=str):
            if va[label] * vb[label] < 0:
                f = lambda x, p, label=label: _value(event, label, x, p)
                x, p, sigma, value, kind = locate_zero(problem, (xa, a.p), (xb, b.p), f, s, event.tol,
                                                       (va[label], vb[label]))
                out.append((sigma, _located(problem, event, label, kind, x, p, value, index, sigma, a, b)))
    return out


def _near_misses(problem, s: Settings, branch: Branch, events: Sequence[Event]) -> list[tuple[float, Located]]:
    """The near misses at the last point but one (z, a, b the last three points: |f| smallest at a), located
    between z and b: [(sigma from z, Located)]."""
    if len(branch) < 3:
        return []
    z, a, b = branch[-3], branch[-2], branch[-1]
    out = []
    for event in events:
        if event.near_miss is None:
            continue
        vz, va, vb = event.of(z), event.of(a), event.of(b)
        for label in sorted(set(vz) & set(va) & set(vb), key=str):
            f0, f1, f2 = vz[label], va[label], vb[label]
            scale = max(abs(event.of(pt).get(label, 0.0)) for pt in branch.points)
            if (f0 * f1 > 0 and f1 * f2 > 0 and abs(f1) < min(abs(f0), abs(f2))
                    and abs(f1) <= event.near_miss * scale):
                f = lambda x, p, label=label: _value(event, label, x, p)
                x, p, sigma, value = locate_minimum(problem, (branch.state(-3), z.p), (branch.state(-1), b.p), f,
                                                    s, event.tol)
                out.append((sigma, _located(problem, event, label, "near miss", x, p, value, len(branch) - 3,
                                            sigma, z, b)))
    return out


def _record(problem, s: Settings, branch: Branch, events: Sequence[Event],
            crossings: list[tuple[float, Located]]) -> list[Located]:
    """The events of the step just accepted, in the order met along the path (by arclength from the point two
    before the last), kept in their `Event.found`."""
    if not events:
        return []
    found = _near_misses(problem, s, branch, events)
    if crossings:
        za = (arclength_norm(problem, s, branch.state(-2) - branch.state(-3), branch[-2].p - branch[-3].p)
              if len(branch) >= 3 else 0.0)
        found += [(za + sigma, located) for sigma, located in crossings]
    found.sort(key=lambda item: item[0])
    for _, located in found:
        next(e for e in events if e.name == located.event).found.append(located)
    if found:
        problem.residual(branch.state(-1), branch[-1].p)  # the problem back at the last point
    return [located for _, located in found]


def _value(event: Event, label: str, x, p) -> float:
    values = {str(k): v for k, v in event.values(x, p).items()}
    if label not in values:
        raise ConvergenceError(f"event {event.name}: the test function {label} left the computed set near p = {p:.8g}")
    return float(values[label])


def _located(problem, event: Event, label: str, kind: str, x, p, value, index, sigma, a: Point,
             b: Point) -> Located:
    data, _ = _measure(problem, x, p, (event,))
    turned = float(a.data.get("tangent_p", 0.0)) * float(b.data.get("tangent_p", 0.0)) < 0
    return Located(event.name, label, kind, x, p, value, index, sigma, turned, data)


class _Path:
    """The branch between two solutions a and b, parametrised by the arclength sigma along their secant: the
    point at sigma is corrected on the hyperplane orthogonal to the secant there, from the chord between the
    nearest points already computed on either side (on that hyperplane too).  A long chord can start far from
    equilibrium (for a nearly incompressible solid the residual of a mixture of two states grows like
    K |grad(x_b - x_a)|^2); then Newton starts from the nearest computed point instead, its first iteration a
    tangent step onto the hyperplane."""

    def __init__(self, problem, s: Settings, a, b, f, values=None):
        self.problem, self.s, self.f = problem, s, f
        (xa, pa), (xb, pb) = a, b
        self.direction = unit_vector(problem, s, xb - xa, pb - pa)
        self.length = arclength_norm(problem, s, xb - xa, pb - pa)
        fa, fb = values if values is not None else (f(xa, pa), f(xb, pb))
        self.cache = {0.0: (xa, pa, fa), self.length: (xb, pb, fb)}

    def __call__(self, sigma: float) -> tuple[np.ndarray, float, float]:
        if sigma not in self.cache:
            left = max(t for t in self.cache if t < sigma)
            right = min(t for t in self.cache if t > sigma)
            (xl, pl, _), (xr, pr, _) = self.cache[left], self.cache[right]
            w = (sigma - left) / (right - left)
            x, p = xl + w * (xr - xl), pl + w * (pr - pl)
            try:
                corr = bordered_newton(self.problem, x, p, self.direction, self.s, tangent=False)
            except ConvergenceError:
                near = self.cache[left if w < 0.5 else right]
                corr = bordered_newton(self.problem, x, p, self.direction, self.s, start=near[:2], tangent=False)
            self.cache[sigma] = (corr.x, corr.p, self.f(corr.x, corr.p))
        return self.cache[sigma]


def locate_zero(problem, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float],
                f: Callable[[np.ndarray, float], float], s: Settings, tol: float,
                values: tuple[float, float] | None = None) -> tuple[np.ndarray, float, float, float, str]:
    """The zero of f on the path between the solutions a = (x, p) and b, f(a) f(b) < 0, by the Illinois
    method on the arclength sigma along their secant, to `tol` in sigma.  Returns (x, p, sigma, f there, kind):
    kind "crossing", or "jump" when the bracket has shrunk a thousandfold with |f| above `JUMP` of its ends' on
    both sides (no zero: two sheets of solutions meet the hyperplanes there)."""
    path = _Path(problem, s, a, b, f, values)
    lo, hi = 0.0, path.length
    f_lo, f_hi = path(lo)[2], path(hi)[2]
    scale = max(abs(f_lo), abs(f_hi))
    w_lo, w_hi, side = f_lo, f_hi, 0  # the weights of regula falsi (halved on the side that stays)
    kind = "crossing"
    for _ in range(200):
        if hi - lo <= tol:
            break
        if hi - lo < 1e-3 * path.length and min(abs(f_lo), abs(f_hi)) > JUMP * scale:
            kind = "jump"
            break
        t = (lo * w_hi - hi * w_lo) / (w_hi - w_lo)
        if not lo < t < hi:
            t = 0.5 * (lo + hi)
        try:
            f_t = path(t)[2]
        except (ConvergenceError, np.linalg.LinAlgError):
            # exactly at a bifurcation point the bordered system is singular: evaluate just beside it
            t = t + 0.01 * (hi - t if hi - t > t - lo else lo - t)
            f_t = path(t)[2]
        if f_t == 0.0:
            lo = hi = t
            break
        if f_t * f_hi < 0:
            lo, f_lo, w_lo = t, f_t, f_t
            w_hi = w_hi / 2 if side == 1 else w_hi
            side = 1
        else:
            hi, f_hi, w_hi = t, f_t, f_t
            w_lo = w_lo / 2 if side == -1 else w_lo
            side = -1
    sigma = lo if abs(f_lo) <= abs(f_hi) else hi
    x, p, value = path(sigma)
    return x, p, sigma, value, kind


def locate_minimum(problem, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float],
                   f: Callable[[np.ndarray, float], float], s: Settings,
                   tol: float) -> tuple[np.ndarray, float, float, float]:
    """The minimum of |f| on the path between the solutions a and b: bounded Brent on the arclength along their
    secant, to `tol` in sigma but no finer than MINIMUM_TOL (a minimum is resolved only to about the square root
    of the rounding of f).  Returns (x, p, sigma, f there)."""
    path = _Path(problem, s, a, b, f)
    best = minimize_scalar(lambda t: abs(path(t)[2]), bounds=(0.0, path.length), method="bounded",
                           options={"xatol": max(tol, MINIMUM_TOL)})
    x, p, value = path(float(best.x))
    return x, p, float(best.x), value
