"""Reading post-buckling branches (Section 5.3): where a path leaves the fundamental branch, its limit point,
Koiter's law over several imperfections, its singular points and the state of the tangent there.

Functions of `continuation.Result` (and of `postbuckling.BranchRun`), computing nothing new except where a state
is examined (`instability_report`, `bulge_angle`, which use the run's problem).  The amplitude A of Section 5.3 is
the column "A" (unsigned); "A_signed" carries the sign of delta A (or of the null vector).
"""

from __future__ import annotations

import math

import numpy as np

from reproduction.continuation.imperfection import LimitPointFit, fit_limit_points
from reproduction.errors import ConvergenceError, InputError
from reproduction.fem.axisymmetric.mesh import INNER, OUTER
from reproduction.physics import impedance
from reproduction.scene import Material

#: Amplitude beyond which a point counts as bifurcated (a hundred times the paper's delta A).
BIFURCATED_AMPLITUDE = 1e-3
#: A mode is localised when fewer than this share of its surface's nodes carry a quarter of its peak.
LOCALISED = 0.1


def departure(result) -> float:
    """P̄ where the imperfect path leaves the fundamental branch: its limit point if it turns there (a fold at
    1e-3 < A < 0.02: the subcritical side), else the first peak of the path's curvature (angle between successive
    tangents per unit arclength), where it bends onto the bifurcated branch.  (A fixed amplitude such as
    A = 1e-3 would not do: with the imperfection in the critical mode, A ~ delta A / (1 - P̄/P̄_c) reaches any
    multiple of delta A at a fixed fraction of P̄_c by construction.)"""
    for fold in result.branch.events("fold"):
        if 1e-3 < fold.data["A"] < 0.02:
            return fold.p
    kappa = result.branch.column("angle") / result.branch.column("ds")
    k = int(np.argmax(kappa > 5.0))
    if kappa[k] <= 5.0:
        raise ConvergenceError("the imperfect path never bends onto a bifurcated branch: no departure found")
    while k + 1 < len(kappa) and kappa[k + 1] > kappa[k]:
        k += 1
    return result.branch[k].p


def bifurcated(result) -> tuple[np.ndarray, np.ndarray]:
    """(A, P̄) of the points beyond the departure (A > BIFURCATED_AMPLITUDE), sorted by A."""
    A, P = result.branch.column("A"), result.branch.column("P")
    keep = A > BIFURCATED_AMPLITUDE
    order = np.argsort(A[keep])
    return A[keep][order], P[keep][order]


def pressure_at(result, A) -> np.ndarray:
    """P̄ on the bifurcated part of a branch (`bifurcated`) at the amplitudes A, by a cubic spline through its
    points (the steps follow the curvature: a straight line between points ten steps apart errs by 1e-3)."""
    from scipy.interpolate import CubicSpline

    A_b, P_b = bifurcated(result)
    keep = np.concatenate([[True], np.diff(A_b) > 0])
    return CubicSpline(A_b[keep], P_b[keep])(np.asarray(A, dtype=float))


def limit_point(result) -> float:
    """P̄ at the first limit point (fold) of the path: where an imperfect path turns on the unstable side."""
    folds = result.branch.events("fold")
    if not folds:
        raise ConvergenceError(f"the path did not turn ({result.status}, {len(result.branch)} points): is this the "
                               "side of the limit point?")
    return folds[0].p


def koiter_fit(runs, kind: str = "transcritical") -> dict:
    """Koiter's law fitted to the limit points of imperfect runs of one sign (`postbuckling.BranchRun`s with
    different delta A; `reproduction.continuation.imperfection.fit_limit_points`): {"delta", "P_fold", "fit"}.
    fit.P_c is the threshold of the discrete model without imperfection, fit.eps the imperfection the perfect mesh
    already has in the critical mode."""
    deltas = [run.delta_A for run in runs]
    if any(d is None for d in deltas):
        raise InputError("koiter_fit: the runs must be imperfect (delta A given), not switched")
    folds = [limit_point(run.result) for run in runs]
    fit: LimitPointFit = fit_limit_points(deltas, folds, kind)
    return {"delta": deltas, "P_fold": folds, "fit": fit}


def first_singular_point(result) -> dict | None:
    """The first point of a branch where the path could not be followed smoothly: a corner turned below the
    checked step (event "sharp") or the end of a run that stopped on "step too small" (with the state of the
    tangent there, the branch's "end" parameter); None if neither."""
    for index, point in enumerate(result.branch.points):
        if point.data.get("event") == "sharp":
            return {"index": index, "P": point.p, "A_signed": point.data["A_signed"], "kind": "sharp corner"}
    if result.status.startswith("step too small"):
        point = result.branch[-1]
        return {"index": len(result.branch) - 1, "P": point.p, "A_signed": point.data["A_signed"],
                "kind": "stop", **result.branch.parameters.get("end", {})}
    return None


def stability_stretches(result) -> list[dict]:
    """The stretches of a branch of one stability under its control (the column n_unstable: the negative
    eigenvalues of the tangent with P̄ and V̄ held, 0 = stable), in order: {n_unstable, stable, first, last (point
    indices), P_first, P_last, A_first, A_last (signed)}."""
    n = result.branch.column("n_unstable")
    P, A = result.branch.column("P"), result.branch.column("A_signed")
    starts = [0] + [k for k in range(1, len(n)) if n[k] != n[k - 1]]
    ends = starts[1:] + [len(n)]
    return [{"n_unstable": int(n[a]), "stable": bool(n[a] == 0), "first": a, "last": b - 1, "P_first": float(P[a]),
             "P_last": float(P[b - 1]), "A_first": float(A[a]), "A_last": float(A[b - 1])}
            for a, b in zip(starts, ends)]


def nearest_point(result, A: float) -> int:
    """The index of the point whose |A| is nearest to A."""
    return int(np.nanargmin(np.abs(result.branch.column("A") - A)))


def bulge_angle(run, A: float) -> dict:
    """Where the outer surface is furthest from the centre at the point of a run nearest |A| = A: the polar angle
    Theta (degrees from the north pole), with that point's A and P̄ (Fig. 10: the equatorial protrusion)."""
    k = nearest_point(run.result, A)
    theta, r = run.problem.surface_radius(run.result.branch.state(k))
    point = run.result.branch[k]
    return {"theta_deg": float(np.degrees(theta[int(np.argmax(r))])), "A": point.data["A"], "P": point.p}


def instability_report(problem, x: np.ndarray, p: float) -> dict:
    """What the tangent looks like at (x, p), e.g. where a branch stopped: the lowest eigenvalue, the surface on
    which its eigenvector peaks ("inner" or "outer"), the polar angle of the peak (degrees from the north pole),
    the share of that surface's nodes carrying more than a quarter of the peak (a few nodes: a mode on the
    element scale, i.e. a surface instability that only the mesh resolves, such as the creasing of a strongly
    compressed face), and the smallest in-plane principal stretch of the wall with where it is (serial)."""
    model = problem.model
    if model.comm.size != 1:
        raise InputError("instability_report runs on one process")
    spectrum = problem.spectrum(x, p)
    lowest = spectrum.pairs[0]
    peaks = {}
    for name, tag in (("inner", INNER), ("outer", OUTER)):
        coords, d1, d2 = model.surface_dofs(tag)
        size = np.hypot(lowest.vector[d1], lowest.vector[d2])
        peaks[name] = (size.max(), coords[int(np.argmax(size))], float(np.mean(size > 0.25 * size.max())))
    surface = max(peaks, key=lambda k: peaks[k][0])
    _, where, share = peaks[surface]
    cells = model.cell_stretches()  # the model holds (x, p) since problem.spectrum
    k = int(np.argmin(cells["in_plane_min"]))
    X = cells["X"][k]
    return {"eigenvalue": lowest.value, "n_unstable": spectrum.n_unstable, "surface": surface,
            "theta_deg": float(np.degrees(np.arctan2(where[0], where[1]))), "share": share,
            "localised": share < LOCALISED, "min_stretch": float(cells["in_plane_min"][k]),
            "min_stretch_R": float(np.hypot(*X)), "min_stretch_theta_deg": float(np.degrees(np.arctan2(*X))),
            "hoop_there": float(cells["hoop"][k]), "max_stretch_there": float(cells["in_plane_max"][k]),
            "field_there": float(cells["field"][k]) if "field" in cells else 0.0, "P": float(p)}


# --- the surface instability of the inner face ------------------------------------------------------------------------
def half_space_function(stretch, hoop, field, pressure, gent: float) -> np.ndarray:
    """Biot's electro-elastic surface-instability function of the DE layer's inner face (an electrode) at a local
    principal state: stretch lambda_w along the face in the meridian plane (the wrinkles' direction), hoop
    stretch lambda_t, the normal one lambda_n = 1/(lambda_w lambda_t) (incompressible), the true field `field`
    normal to the face and the pressure P̄ on it; Gent G^d, mu^d = 1.

    The impedance method's half-space limit (`impedance.surface_bifurcation_function`, its m -> infinity at r_i)
    is written for the equibiaxial state of the sphere; there its incremental moduli in the (r, theta) plane are
    f1 b_r, f1 b_theta, f2 b_r^2, f2 b_r b_theta, f2 b_theta^2 with b the principal components of B (b_r =
    lambda^-4, b_theta = lambda^2) and f1 = 2 W_1, f2 = 4 W_11 at I_1, and the hoop direction enters only through
    I_1.  So the local state is the equibiaxial one of the same ratio b_theta/b_r = (lambda_w/lambda_n)^2, i.e.
    lambda_eq = (lambda_w/lambda_n)^(1/3), with a Gent material (mu', G') whose f1, f2 there equal the local
    state's moduli rescaled (f1' = f1 lambda_n^2 lambda_eq^4, f2' = f2 lambda_n^4 lambda_eq^8; G' = 2 f1'/f2' +
    I_1(lambda_eq) - 3, mu' = 2 f1'^2/(f2' G')), every stress then divided by mu' (the criterion is homogeneous:
    pressure P̄/mu', field/sqrt(mu')).  Checks (tests/test_postbuckling.py): the equibiaxial state maps onto
    itself, and plane strain (lambda_t = 1, neo-Hookean, no load) has Biot's root lambda_w = 0.5437.
    Arrays broadcast; the sign changes where the face becomes unstable to wrinkles of every short wavelength."""
    lam_w, lam_t, d, P = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (stretch, hoop, field, pressure)))
    out = np.empty(lam_w.shape)
    for index in np.ndindex(lam_w.shape):  # one equivalent material per state
        lam, lam_n = lam_w[index], 1.0 / (lam_w[index] * lam_t[index])
        I1 = lam**2 + lam_n**2 + lam_t[index] ** 2
        denominator = 1.0 - (I1 - 3.0) / gent
        f1, f2 = 1.0 / denominator, 2.0 / (gent * denominator**2)
        lam_eq = (lam / lam_n) ** (1.0 / 3.0)
        f1_eq, f2_eq = f1 * lam_n**2 * lam_eq**4, f2 * lam_n**4 * lam_eq**8
        if f2_eq > 0:
            G = 2.0 * f1_eq / f2_eq + 2.0 * lam_eq**2 + lam_eq**-4 - 3.0
            mu = 2.0 * f1_eq**2 / (f2_eq * G)
        else:  # neo-Hookean
            G, mu = math.inf, f1_eq
        states = impedance.WallStates(R_i=np.ones(1), R_m=np.full(1, 2.0), r_i=np.array([lam_eq]),
                                      Q=np.array([d[index] / math.sqrt(mu) * lam_eq**2]), P=np.array([P[index] / mu]),
                                      material=Material(mu_ratio=1.0, Gd=G, Ge=G), has_de_layer=True,
                                      has_elastic_layer=False)
        out[index] = impedance.surface_bifurcation_function(states)[0]
    return out


def surface_stretch_limit(hoop: float, field: float, pressure: float, gent: float, lo: float = 0.2) -> float | None:
    """The stretch along the face at which `half_space_function` changes sign, the hoop stretch, field and
    pressure held (None if it keeps its sign down to `lo`): the half-space of that state is stable above it."""
    from scipy.optimize import brentq

    f = lambda lam: float(half_space_function(lam, hoop, field, pressure, gent))
    grid = np.linspace(1.0 / np.sqrt(hoop), lo, 81)  # from equal in-plane stretches (stable) into compression
    values = [f(lam) for lam in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if fa * fb < 0:
            return float(brentq(f, b, a, xtol=1e-10))
    return None


#: The onset of creasing of a neo-Hookean half-space compressed in plane strain: a compressive strain of 0.35
#: (Hong, Zhao & Suo, Appl. Phys. Lett. 95, 111901, 2009; Hohlfeld & Mahadevan, Phys. Rev. Lett. 106, 105702,
#: 2011), before Biot's linear surface instability at 0.5437.
CREASE_STRETCH = 0.65


def surface_instability(report: dict, material) -> dict:
    """The local state at a point of a branch (`instability_report`: the cell of the smallest in-plane stretch)
    against the surface instabilities of a half-space in that state: Biot's linear one (`surface_stretch_limit`
    at the same hoop stretch, field and pressure; `ratio` = stretch / limit, below 1 beyond it) and the nonlinear
    creasing, from its plane-strain threshold CREASE_STRETCH (for a neo-Hookean solid a hoop stretch lambda_t only
    rescales the plane problem: the equivalent plane-strain stretch is lambda_w sqrt(lambda_t); the Gent
    stiffening at I_1 - 3 ~ 0.3 << G^d is negligible there); and the cell's incompressibility J."""
    lam, hoop, field, P = report["min_stretch"], report["hoop_there"], report["field_there"], report["P"]
    limit = surface_stretch_limit(hoop, field, P, material.Gd)
    return {"stretch": lam, "normal": report["max_stretch_there"], "hoop": hoop, "field": field, "P": P,
            "J": lam * report["max_stretch_there"] * hoop, "biot_limit": limit,
            "ratio": None if limit is None else lam / limit, "plane_strain_stretch": lam * math.sqrt(hoop),
            "crease_stretch": CREASE_STRETCH, "beyond_crease": lam * math.sqrt(hoop) < CREASE_STRETCH,
            "beyond_biot": limit is not None and lam < limit}
