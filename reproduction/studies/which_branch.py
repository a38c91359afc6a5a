"""Which branch a balloon takes at a (2m+1)-fold threshold of the 3D shell.

On the spherical base state the kernel at a threshold of degree m is V_m, the spherical harmonics of degree m,
on which O(3) acts irreducibly.  By the equivariant branching lemma a branch of equilibria leaves the threshold
along each axial isotropy type Sigma (a subgroup whose fixed-point space in V_m is a line, `harmonics.axial_types`:
for m = 5 the axisymmetric O(2)^- and D2^d..D5^d; for m = 4 O(2) and the octahedral O).  For odd m, -I acts as -1
on V_m and every such branch is a pitchfork; for even m each is transcritical and its two halves +-v are different
shapes (`harmonics.type_invariants`: O(2)+ and O(2)-, O+ and O-).

Every branch here is followed as the paper follows the axisymmetric one (Section 5.2): on an imperfect mesh.  A
branch leaves the threshold along a direction of its type only if the balloon's symmetry holds it there, and the
discrete sphere is not O(3)-symmetric: near the threshold its eleven (for m = 5) nearly singular directions make
Newton's basin on the perfect mesh tiny (within a few per cent of the load, a corrector on the hyperplane of one
kernel direction wanders off or stalls: measured, docs/fem3d.md).  A mesh moved radially by delta f(X/|X|)
(`imperfections.harmonic`, uniform through the wall) with f of degree m and unit RMS over the sphere dominates the
mesh's own imperfection and picks the branch:

* **by type**: f = sqrt(4 pi) v_Sigma for each type, so that the imperfect balloon keeps the symmetry Sigma (on a
  sphere Fix(Sigma) is invariant, and the path stays in it to the mesh's accuracy);
* **at random**: f with independent standard normal coefficients (`random_direction`: a rotation-invariant
  distribution, no type preferred), one per seed: the generic imperfect balloon.

From the perfect fundamental state at START_FRACTION of the threshold load each path is followed by
pseudo-arclength (`continuation.pseudo_arclength`) through its limit point (the largest |P̄| it reaches: the
imperfect balloon's snap load under pressure control) until A (Section 5.3) passes `A_end`.  Each point records
P̄, the energy, A, the RMS departure a of the outer surface from a sphere (its radial position's spherical-harmonic
degrees 2..12, the imperfection's own included) and a_m of degree m alone, and the pattern of its degree-m part
(`pattern`: the nearest type by rotation-invariant moments, so that a path that drifts off its type is seen).

Energies at equal load.  The total potential Pi = int W* - P̄ V_cav at held P̄ and V̄ is stationary at every
equilibrium, and along a path of equilibria dPi/dP̄ = -V_cav, so Pi(P̄) is interpolated on each monotone piece of a
path by cubic Hermite in P̄ (`energy_at`).  Below the limit point an imperfect path holds two equilibria at each
load, the stable one before the limit point and the saddle after it; their difference is the barrier the balloon
must cross to snap at that load (`barriers`).  The type with the lowest limit load and the lowest barriers is the
one a balloon leaves by; the random seeds say which pattern an imperfect balloon actually takes.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
import time
from typing import Callable

import numpy as np
from mpi4py import MPI
from scipy.interpolate import CubicHermiteSpline

from reproduction import continuation
from reproduction.errors import ConvergenceError, InputError
from reproduction.fem.axisymmetric import detect, imperfections
from reproduction.fem.axisymmetric.problem import natural_to
from reproduction.fem.shell import detect as detect3d
from reproduction.fem.steps import arclength_settings, direction_of
from reproduction.log import progress
from reproduction.physics import harmonics
from reproduction.scene.settings import Stepping
from reproduction.store import Store
from reproduction.studies import postbuckling

#: the imperfect paths start from the perfect fundamental state at this fraction of the critical load
START_FRACTION = 0.9
#: loads at which the barriers are compared: these fractions of the way from the start load to the lowest limit
#: load of all the paths
ENERGY_LEVELS = (0.0, 0.25, 0.5, 0.75)
#: the degrees of the departure from a sphere that `a` sums (0: the breathing, 1: a translation, not a shape)
SHAPE_DEGREES = (2, 12)


def random_direction(m: int, seed: int) -> np.ndarray:
    """A unit vector of V_m from the rotation-invariant distribution: independent standard normal coefficients on
    the orthonormal basis Y_mk (D_m(g) is orthogonal, so every rotation of the field is as likely)."""
    c = np.random.default_rng(seed).standard_normal(2 * m + 1)
    return c / np.linalg.norm(c)


def pattern(coefficients: np.ndarray) -> dict:
    """The pattern of a field of one degree: its nearest axial type (signed for even m), the distance in shape
    invariants to every type (`harmonics.type_distances`), and its RMS over the sphere."""
    c = np.asarray(coefficients, dtype=float)
    to_each = harmonics.type_distances(c)
    name = min(to_each, key=to_each.get)
    return {"type": name, "distance": to_each[name], "distances": to_each,
            "rms": float(np.linalg.norm(c) / math.sqrt(4 * math.pi))}


def energy_at(P: np.ndarray, energy: np.ndarray, volume: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """Pi(P̄) at `levels` on one path of equilibria, cubic Hermite in P̄ with dPi/dP̄ = -V_cav (exact along any path
    of equilibria at held V̄); only the part of the path from its start on which P̄ is monotone is used."""
    P, energy, volume = (np.asarray(v, dtype=float) for v in (P, energy, volume))
    n = _monotone(P)
    P, energy, volume = P[:n], energy[:n], volume[:n]
    order = np.argsort(P)
    levels = np.asarray(levels, dtype=float)
    if np.any(levels < P[order[0]] - 1e-12) or np.any(levels > P[order[-1]] + 1e-12):
        raise InputError(f"loads {levels} outside the path's monotone part [{P[order[0]]:.6g}, {P[order[-1]]:.6g}]")
    return CubicHermiteSpline(P[order], energy[order], -volume[order])(levels)


def common_loads(paths: dict, P_start: float) -> list[float]:
    """The loads at which the paths' barriers are compared: the fractions ENERGY_LEVELS of the way from the start
    load to the lowest limit load among the paths whose limit point lies inside them ([] if none has one)."""
    limits = [abs(p["limit"]["P"]) for p in paths.values() if 0 < p["limit"]["index"] < len(p["rows"]) - 1]
    if not limits:
        return []
    return [P_start + f * (math.copysign(min(limits), P_start) - P_start) for f in ENERGY_LEVELS]


def barriers(rows: list[dict], levels) -> list[float]:
    """Pi of the saddle less Pi of the stable state at each load of `levels`: a path's rows split at its limit
    point (the largest |P̄|), each piece interpolated by `energy_at`."""
    k = _limit_index(rows)
    if k in (0, len(rows) - 1):
        raise InputError(f"the path has no limit point inside it (largest |P̄| at point {k} of {len(rows)})")
    stable, saddle = rows[: k + 1], rows[k:]
    pieces = [energy_at([r["P"] for r in part], [r["energy"] for r in part], [r["cavity_volume"] for r in part],
                        levels) for part in (stable, saddle)]
    return (pieces[1] - pieces[0]).tolist()


# --- the finite-element computations ------------------------------------------------------------------------
def _departure(problem, x, p, m: int, offset: np.ndarray) -> np.ndarray:
    """The spherical-harmonic coefficients (degrees 0..12) of the radial departure of the outer surface from the
    sphere at (x, p): u_R, plus `offset`, the imperfection's own departure (the moved mesh nodes) in degree m."""
    problem.load(x, p)
    c = problem.outer_harmonics().coefficients(problem.model.w.x.array)
    c[m * m:(m + 1) ** 2] += offset
    return c


#: The steps of the imperfect paths: those of `Stepping` with steps of at most 2e-2, at most 80 points.
PATH_STEPS = Stepping(ds_max=2e-2, max_steps=80)
#: Their continuation beyond the defaults of `continuation.Settings`: the factorisation reused, and a corrector that
#: gives up after three poor Newton steps (each factorisation of the 3D shell costs tens of seconds).  The step grows
#: back at once after a failure (no calm_points): a typed path passes branch points where every corrector fails, and
#: held short steps creep towards them without end (docs/fem3d.md, "What the paths cost").
PATHS = continuation.Settings(reuse_factorisation=True, stall_factorisations=3)


def _settings(side: str, max_steps: int) -> continuation.Settings:
    return arclength_settings(PATH_STEPS, direction_of(side), PATHS, max_steps=max_steps)


def _path_rows(problem, result, m: int, offset: np.ndarray) -> list[dict]:
    """The points of a continuation run as plain rows, each with its departure from a sphere (its RMS `a`, and
    `rms_by_degree` for the degrees of SHAPE_DEGREES) and the pattern of its degree-m part."""
    lo, hi = SHAPE_DEGREES
    rows = []
    for k, point in enumerate(result.branch):
        d = point.data
        c = _departure(problem, result.branch.state(k), point.p, m, offset)
        rms = np.sqrt(harmonics.degree_energies(c)[lo:hi + 1] / (4 * math.pi))  # a_l of each degree l
        shape = pattern(c[m * m:(m + 1) ** 2])
        rows.append({"P": float(point.p), "V": float(d["V"]), "lambda_bar": float(d["lambda_bar"]),
                     "energy": float(d["energy"]), "cavity_volume": float(d["cavity_volume"]), "A": float(d["A"]),
                     "a": float(np.linalg.norm(rms)), "a_m": shape["rms"],
                     "type": shape["type"], "type_distance": shape["distance"], "distances": shape["distances"],
                     "tangent_p": float(d["tangent_p"]),
                     "rms_by_degree": rms.tolist()})
    return rows


def odd_share(row: dict) -> float:
    """The share of a row's departure from the sphere held by odd degrees, sum over odd l of a_l^2 / sum of a_l^2
    (degrees SHAPE_DEGREES): 0 for a shape symmetric under x -> -x (two antipodal dimples, O(2)- of even m),
    of order one half for one dimple on one side, which the degree-m pattern alone does not tell apart."""
    lo = SHAPE_DEGREES[0]
    power = np.square(row["rms_by_degree"])
    odd = (np.arange(lo, lo + len(power)) % 2 == 1)
    return float(power[odd].sum() / power.sum())


def _stability(problem, x, p) -> dict:
    spectrum = problem.spectrum(x, p)
    return {"n_unstable": int(spectrum.n_unstable),
            "lowest": [[float(q.value), int(q.degree)] for q in spectrum.pairs[:6]]}


def fundamental_at(problem, a, P: float) -> np.ndarray:
    """The perfect fundamental state at the load P̄ (pressure control), reached from the sample a by natural
    continuation (`natural_to`)."""
    problem.load(a.x, a.p)
    return natural_to(problem, P, "P")


def imperfect_path(problem, x_start, P_start: float, coefficients: np.ndarray, side: str,
                   amplitude: float, A_end: float, max_steps: int = PATH_STEPS.max_steps, label: str = "",
                   quiet: bool = True) -> dict:
    """The path of the shell whose mesh is moved radially by amplitude f, f = sum_k c_k Y_mk with the given
    coefficients (|c| = sqrt(4 pi): f of unit RMS), from the perfect fundamental state (x_start, P_start) through
    its limit point until A passes `A_end`; the mesh is restored afterwards.  Plain data: the rows, the limit point,
    the pattern at the end, the stability there and what the path cost (seconds, factorisations, refused steps
    and, of those, failed correctors); and `end_state`, the model's part of the last state (its owned values, an
    array: `which_branch` keeps it apart, for the fields)."""
    model = problem.model
    m = (len(coefficients) - 1) // 2
    nodes = model.msh.geometry.x.copy()
    try:
        moved(model, lambda: imperfections.harmonic(model.msh, coefficients, amplitude))
        factorised = problem.counts["factorisations"]
        result = continuation.pseudo_arclength(problem, x_start, P_start, _settings(side, max_steps), quiet=quiet,
                                               label=label or "imperfect path",
                                               stop=lambda point: point.data["A"] > A_end)
        cost = {"seconds": result.seconds, "factorisations": problem.counts["factorisations"] - factorised,
                "refused": result.rejected,
                "failed_correctors": int(sum(point.data.get("failures") or 0 for point in result.branch))}
        rows = _path_rows(problem, result, m, amplitude * np.asarray(coefficients, dtype=float))
        stability = _stability(problem, result.branch.state(-1), result.branch[-1].p)
        end_state = np.asarray(result.branch.state(-1))[:model.n_owned].copy()
    finally:
        moved(model, lambda: np.copyto(model.msh.geometry.x, nodes))
    k = _limit_index(rows)
    last = rows[-1]
    return {"imperfection": pattern(coefficients), "amplitude": amplitude, "status": result.status, "rows": rows,
            "limit": {"P": rows[k]["P"], "A": rows[k]["A"], "a": rows[k]["a"], "index": k},
            "type": last["type"], "type_distance": last["type_distance"], "A": last["A"], "a": last["a"],
            "stability_end": stability, "cost": cost, "end_state": end_state}


def imperfections_of(m: int, types=(), seeds=()) -> list[tuple[str, np.ndarray]]:
    """[(label, coefficients of f on Y_mk, |c| = sqrt(4 pi))] of the paths: one per axial type of degree m (those of
    `types`, all if empty), then one per random seed ("seed 1")."""
    runs = [(name, math.sqrt(4 * math.pi) * harmonics.signed_vector(m, name))
            for name in harmonics.type_invariants(m) if not types or name in types]
    return runs + [(f"seed {seed}", math.sqrt(4 * math.pi) * random_direction(m, seed)) for seed in seeds]


def moved(model, move) -> None:
    """Move the mesh nodes (`move()`) and refresh the model's reference (its cavity volume at u = 0, the nodes'
    actual coordinates), which `refresh_reference` reads from the state: at zero displacement, the state kept."""
    state = model.get_state()
    model.set_state(np.zeros(model.n_owned))
    move()
    model.refresh_reference()
    model.set_state(state)


def which_branch(scene, side: str = "compression", log=None, comm=MPI.COMM_WORLD, mesh=None, memo=None,
                 critical_of: Callable | None = None, end: Callable | None = None) -> dict:
    """The module docstring's computations for `scene` (3D model, pressure control) on `side`, with the settings
    of `scene.which_branch` (seeds, types, imperfection, A_end, axisymmetric): plain data with `detection` (the
    first crossing of the 3D detection), `typed` {type: path}, `random` [path per seed], `barriers` at common
    loads, `axisymmetric` {type: comparison} (the axisymmetric model's imperfect path with the same imperfection
    against the 3D path of each axisymmetric type: O(2)^- for odd m, O(2)+ and O(2)- for even m) and `verdict`.

    `memo(name, compute)` returns the kept value of `compute()` for one piece of the study ("threshold", then each
    path by its label), so that a study stopped part way resumes at the first path it lacks (the pipeline keeps
    them in the results store); the detection runs only if some piece is missing.  `critical_of(scene, side, store)`
    gives the impedance threshold {m, lambda_i, P, V} that the axisymmetric comparison starts from (the pipeline's
    `critical_of`), needed with `which_branch.axisymmetric`.  `end(name, compute)` keeps the last state of each path
    computed (`compute()`, an array of the serial model's values; the pipeline keeps it in the store beside the
    path, for the fields); not called under MPI."""
    if scene.loading.control != "P":
        raise InputError(f"control {scene.loading.control!r}: which branch is computed along a pressure-controlled "
                         "path")
    settings = scene.which_branch
    amplitude, A_end = settings.imperfection, settings.A_end
    rank0 = comm.rank == 0
    given = log  # the detection's own logging (its refused steps at DEBUG) unless a caller takes its lines
    if log is None:
        log = progress if rank0 else (lambda msg: None)
    memo = memo or (lambda name, compute: compute())
    start_time = time.perf_counter()
    scene = scene.replace(fem=dataclasses.replace(scene.fem, max_bifurcations=1))
    computed = {}  # the detection, then the perfect state at the start: made once, and only if a piece needs them

    def detection():
        if "det" not in computed:
            det = detect3d.run_detection(scene, side, log=given, comm=comm, mesh=mesh)
            if det.out["first"] is None:
                raise ConvergenceError(f"no bifurcation to leave: {det.out.get('reason')}")
            computed["det"] = det
        return computed["det"]

    def threshold():
        det = detection()
        first = det.out["first"]
        return {"mesh": det.out["mesh"], "dofs": det.out["dofs"],
                "first": {k: first[k] for k in ("P", "V", "lambda_i", "m", "multiplicity", "rank", "purity", "split")}}

    found = memo("threshold", threshold)
    first = found["first"]
    m = int(first["m"])
    types = settings.types
    unknown = sorted(set(types) - set(harmonics.type_invariants(m)))
    if unknown:
        raise InputError(f"types {unknown} are not axial types of the critical degree m = {m}: "
                         f"{', '.join(harmonics.type_invariants(m))}")
    P_start = START_FRACTION * first["P"]

    def start():
        det = detection()
        if "x" not in computed:
            computed["x"] = fundamental_at(det.problem, det.brackets[0][0], P_start)
        return det.problem, computed["x"]

    runs = imperfections_of(m, types, settings.seeds)
    paths = {}
    for label, coefficients in runs:
        def compute(label=label, coefficients=coefficients):
            problem, x_start = start()
            log(f"{label}: imperfection of RMS {amplitude:g}, from P̄ = {P_start:.6g} "
                f"({time.perf_counter() - start_time:.0f} s)")
            path = imperfect_path(problem, x_start, P_start, coefficients, side, amplitude, A_end, label=label,
                                  quiet=not rank0)
            state = path.pop("end_state", None)
            if end is not None and state is not None and comm.size == 1:
                end(label, lambda: state)
            return path

        path = paths[label] = memo(label, compute)
        log(f"  {label}: limit P̄ = {path['limit']['P']:.6g} at A = {path['limit']['A']:.4g}; at A = {path['A']:.4g} "
            f"P̄ = {path['rows'][-1]['P']:.6g}, pattern {path['type']} ({path['type_distance']:.3g}), "
            f"{path['stability_end']['n_unstable']} unstable")
    levels = common_loads(paths, P_start)
    out_barriers = {}
    if levels:
        out_barriers = {"P": levels, "barrier": {}}
        for label, path in paths.items():
            try:
                out_barriers["barrier"][label] = barriers(path["rows"], levels)
            except InputError as err:
                out_barriers["barrier"][label] = str(err)
    typed = {label: p for label, p in paths.items() if not label.startswith("seed")}
    random_paths = [p for label, p in paths.items() if label.startswith("seed")]
    # the axisymmetric model's imperfection +-P_m: for odd m one shape (O(2)^-), for even m two (poles out, in)
    signs = {"O(2)^-": "+"} if m % 2 else {"O(2)+": "+", "O(2)-": "-"}
    wanted = {name: sign for name, sign in signs.items() if settings.axisymmetric and name in typed}
    axi_first = axisymmetric_threshold(scene, side, m) if wanted else None  # one detection serves both signs
    compared = {name: axisymmetric_comparison(scene, side, typed[name], m, amplitude, A_end, first["P"], critical_of,
                                              axi_first, sign)
                for name, sign in wanted.items()}
    lowest = min(typed, key=lambda name: abs(typed[name]["limit"]["P"])) if typed else None
    # past a transcritical threshold a path may turn above P̄_c: the balloons that snap are those that turn below it
    snapping = sorted((name for name in typed if abs(typed[name]["limit"]["P"]) < abs(first["P"])),
                      key=lambda name: abs(typed[name]["limit"]["P"]))
    taken = [p["type"] for p in random_paths]
    return {"geometry": scene.part("geometry")["geometry"], "material": scene.part("material")["material"],
            "V": scene.loading.V, "side": side, "mesh": found["mesh"], "dofs": found["dofs"], "ranks": comm.size,
            "m": m, "imperfection": amplitude, "A_end": A_end, "detection": first,
            "start": {"P": P_start}, "typed": typed, "random": random_paths, "barriers": out_barriers,
            "axisymmetric": compared,
            "verdict": {"lowest_limit_load": lowest, "limit_below_threshold": snapping, "taken": taken,
                        "most_taken": max(set(taken), key=taken.count) if taken else None},
            "seconds": time.perf_counter() - start_time}


def axisymmetric_threshold(scene, side: str, m: int) -> dict:
    """The axisymmetric model's first bifurcation on the path of `scene` (its mesh of the same level), by its own
    detection; ConvergenceError unless it is of mode m."""
    axi = scene.replace(asks=("fem",), fem=dataclasses.replace(scene.fem, model="axisymmetric", max_bifurcations=1))
    found = detect.detect(axi, side, log=lambda msg: None)["first"]
    if found is None or found["m"] != m:
        raise ConvergenceError(f"the axisymmetric model's first bifurcation is not of mode {m}: {found}")
    return found


def axisymmetric_comparison(scene, side: str, path: dict, m: int, amplitude: float, A_end: float,
                            P_c: float, critical_of: Callable | None, found: dict, sign: str = "+") -> dict:
    """The axisymmetric model's imperfect path with the same imperfection, `sign` P_m(cos Theta) e_R of peak
    amplitude amplitude sqrt(2m+1) (the RMS of P_m over the sphere is 1/sqrt(2m+1)), on its mesh of the same level,
    against the 3D path of the axisymmetric type of that shape: the limit loads and P̄ at equal A past the limit
    point, also as fractions of each model's own threshold (the axisymmetric one's from its detection, the 3D
    one's `P_c`), since the coarse meshes place the thresholds a few per cent apart; `critical_of(scene, side, store)`
    the impedance threshold of the axisymmetric scene, from which its branch starts; `found`: the axisymmetric
    model's first bifurcation (`axisymmetric_threshold`)."""
    if critical_of is None:
        raise InputError("which_branch.axisymmetric: the comparison starts from the impedance threshold; pass "
                         "critical_of (the pipeline's), or set axisymmetric = false")
    axi = scene.replace(asks=("postbuckling",), fem=dataclasses.replace(scene.fem, model="axisymmetric"),
                        postbuckling={"shape": "legendre", "delta_A": amplitude * math.sqrt(2 * m + 1), "signs": sign,
                                      "A_max": A_end})
    with tempfile.TemporaryDirectory() as folder:
        store = Store(folder)
        critical = critical_of(axi, side, store)
        (run,) = postbuckling.branch_runs(axi, side, critical, store)
        branch = run.result.branch
        P, A = branch.column("P"), branch.column("A")
    k = int(np.argmax(np.abs(P)))  # the axisymmetric path's limit point
    P, A = P[k:][: _monotone(A[k:])], A[k:][: _monotone(A[k:])]
    rows = path["rows"][path["limit"]["index"]:]
    A3, P3 = np.array([r["A"] for r in rows]), np.array([r["P"] for r in rows])
    A3, P3 = A3[: _monotone(A3)], P3[: _monotone(A3)]
    A_common = np.linspace(max(A[0], A3[0]), min(A[-1], A3[-1]), 5)
    P_axi = np.interp(A_common, A, P)
    P_3d = np.interp(A_common, A3, P3)
    axi_c = found["P"]
    return {"impedance_P_c": critical["P"], "P_c": axi_c, "P_c_3d": P_c, "limit_P": float(P[0]),
            "limit_A": float(A[0]), "limit_P_3d": path["limit"]["P"], "knockdown": float(P[0] / axi_c),
            "knockdown_3d": path["limit"]["P"] / P_c,
            "A": A_common.tolist(), "P": P_axi.tolist(), "P_3d": P_3d.tolist(),
            "P_over_P_c": (P_axi / axi_c).tolist(), "P_over_P_c_3d": (P_3d / P_c).tolist()}


def _monotone(values) -> int:
    """The length of the prefix of `values` on which they move strictly in the direction of their first step."""
    steps = np.sign(np.diff(np.asarray(values, dtype=float)))
    if steps.size == 0:
        return len(values)
    turns = np.nonzero(steps != steps[0])[0]
    return int(turns[0]) + 1 if turns.size else len(values)


def _limit_index(rows: list[dict]) -> int:
    """The limit point of a path under pressure control: the point of largest |P̄|."""
    return int(np.argmax(np.abs([r["P"] for r in rows])))
