"""Real spherical harmonics, the O(3) action on each degree, and its isotropy types.

On a spherical base state every mode of degree m is (2m+1)-fold degenerate: the kernel at a threshold is the
space V_m of spherical harmonics of degree m, on which O(3) acts by f -> f o g^-1.  This module gives

* an orthonormal real basis Y_lk (k = -l..l) of each V_l on the unit sphere (`real_harmonics`) and the
  least-squares coefficients of a field sampled at points of the sphere (`fit`, `degree_energies`): what
  identifies the degree m of a computed null space;
* the matrices D_l(g) of the action of a rotation (`rotation_matrix`), and the fixed-point space of a
  subgroup given by generators (`fixed_space`), with -I acting as (-1)^l;
* the isotropy types of O(3) with a one-dimensional fixed-point space in V_l (`axial_types`): by the
  equivariant branching lemma a branch of solutions leaves the threshold along each of them (Golubitsky, Stewart
  & Schaeffer, Singularities and groups in bifurcation theory II, ch. XIII; Ihrig & Golubitsky 1984), computed
  here from the groups' generators rather than read from a table;
* rotation-invariant shape measures of a field of one degree (`shape_invariants`), which tell the types apart
  whatever the orientation the mesh picks (`nearest_type`).

Pure numpy and scipy: no finite elements.  Points are (n, 3) arrays of unit vectors.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np
from scipy.special import lpmv

from reproduction.errors import InputError


def n_harmonics(L: int) -> int:
    """Number of harmonics of degrees 0..L."""
    return (L + 1) ** 2


def index(l: int, k: int) -> int:
    """Column of Y_lk in `real_harmonics` (degrees in order, k = -l..l within a degree)."""
    return l * l + l + k


def real_harmonics(points: np.ndarray, L: int) -> np.ndarray:
    """Y_lk at the points, (n, (L+1)^2): orthonormal on the unit sphere,
    Y_l0 = N_l0 P_l(cos theta), Y_lk = sqrt(2) N_lk P_l^|k|(cos theta) (cos k phi for k > 0, sin |k| phi for k < 0),
    N_lk^2 = (2l+1)/(4 pi) (l-|k|)!/(l+|k|)!, theta the polar angle from e_3 and phi the azimuth."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise InputError(f"points must be an (n, 3) array, got shape {p.shape}")
    r = np.linalg.norm(p, axis=1)
    if np.any(r == 0):
        raise InputError("a point at the centre has no direction")
    cos_theta = np.clip(p[:, 2] / r, -1.0, 1.0)
    phi = np.arctan2(p[:, 1], p[:, 0])
    out = np.empty((len(p), n_harmonics(L)))
    for l in range(L + 1):
        for k in range(-l, l + 1):
            a = abs(k)
            norm = math.sqrt((2 * l + 1) / (4 * math.pi) * math.exp(math.lgamma(l - a + 1) - math.lgamma(l + a + 1)))
            legendre = lpmv(a, l, cos_theta)
            if k == 0:
                out[:, index(l, k)] = norm * legendre
            else:
                trig = np.cos(a * phi) if k > 0 else np.sin(a * phi)
                out[:, index(l, k)] = math.sqrt(2.0) * norm * legendre * trig
    return out


def normal_equations(points: np.ndarray, values: np.ndarray, L: int) -> tuple[np.ndarray, np.ndarray]:
    """(A^T A, A^T b) of the least-squares fit of values (n,) or (n, q) by the harmonics of degree <= L at the
    points: summed over the ranks of a distributed sample before `fit` solves them."""
    A = real_harmonics(points, L)
    return A.T @ A, A.T @ np.asarray(values, dtype=float)


def fit(gram: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Coefficients c_lk of the least-squares fit from its normal equations; InputError if the sample cannot
    resolve the degrees asked (too few or badly spread points)."""
    condition = np.linalg.cond(gram)
    if not condition < 1e10:
        raise InputError(f"the points do not resolve the spherical harmonics asked (condition {condition:.3g})")
    return np.linalg.solve(gram, rhs)


def degree_energies(coefficients: np.ndarray) -> np.ndarray:
    """sum_k c_lk^2 per degree l (an L^2 norm squared on the unit sphere), for coefficients (n_harmonics,) or
    (n_harmonics, q) (summed over the q fields: the content of a subspace)."""
    c = np.asarray(coefficients, dtype=float)
    L = int(round(math.sqrt(c.shape[0]))) - 1
    if n_harmonics(L) != c.shape[0]:
        raise InputError(f"{c.shape[0]} coefficients are not a full set of degrees 0..L")
    c2 = c**2 if c.ndim == 1 else (c**2).sum(axis=1)
    return np.array([c2[l * l:(l + 1) ** 2].sum() for l in range(L + 1)])


def dominant_degree(coefficients: np.ndarray) -> tuple[int, float]:
    """(l, share): the degree holding the largest part of the squared norm, and that part."""
    e = degree_energies(coefficients)
    total = e.sum()
    l = int(np.argmax(e))
    return l, float(e[l] / total) if total > 0 else 0.0


# --- the O(3) action on V_l ----------------------------------------------------------------------------------
def _sample_points(L: int) -> np.ndarray:
    """Enough well-spread points to determine any field of degree <= L exactly (a Fibonacci sphere)."""
    n = 4 * n_harmonics(L) + 16
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = math.pi * (1 + math.sqrt(5)) * i
    s = np.sqrt(1 - z**2)
    return np.column_stack([s * np.cos(phi), s * np.sin(phi), z])


def rotation(axis, angle: float) -> np.ndarray:
    """The rotation by `angle` about `axis` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def rotation_matrix(l: int, g: np.ndarray) -> np.ndarray:
    """D_l(g): (g f)(x) = f(g^-1 x) on the basis Y_l., i.e. sum_k c_k Y_lk o g^-1 = sum_j (D c)_j Y_lj, for an
    orthogonal g (det -1 allowed: -I acts as (-1)^l)."""
    x = _sample_points(l)
    A = real_harmonics(x, l)[:, l * l:(l + 1) ** 2]
    B = real_harmonics(x @ np.asarray(g), l)[:, l * l:(l + 1) ** 2]  # rows: Y_lk(g^-1 x) = Y_lk(g^T x)
    D, *_ = np.linalg.lstsq(A, B, rcond=None)
    return D


def fixed_space(l: int, generators) -> np.ndarray:
    """An orthonormal basis (columns) of the vectors of V_l fixed by every generator (orthogonal 3x3)."""
    n = 2 * l + 1
    rows = [rotation_matrix(l, g) - np.eye(n) for g in generators] or [np.zeros((1, n))]
    _, s, vt = np.linalg.svd(np.vstack(rows))
    s = np.concatenate([s, np.zeros(n - len(s))])
    return vt[s < 1e-8].T


@dataclass(frozen=True)
class IsotropyType:
    """A subgroup of O(3) by name and generators, and the unit vector of V_l spanning its fixed-point space."""

    name: str
    generators: tuple
    vector: np.ndarray  # coefficients of Y_l., unit norm


def _candidates(l: int) -> dict[str, tuple[float, list[np.ndarray]]]:
    """{name: (order, generators)} of the closed subgroups of O(3) that can be axial in V_l (Golubitsky et al.
    II, XIII §8-9): the subgroups of SO(3) (for even l, -I acts trivially, so H and H + Z_2^c have the same
    fixed points) and, for odd l, the twisted subgroups H^- = K u (-I)(H - K) of the pairs K < H of index 2."""
    z, x = np.array([0, 0, 1.0]), np.array([1.0, 0, 0])
    minus = -np.eye(3)
    flip = rotation(x, math.pi)  # a 2-fold axis normal to e_3
    so2 = [rotation(z, a) for a in (0.3, 1.1)]  # two generic angles: dense in SO(2)
    # the octahedral group O of the cube with faces normal to the axes, and its tetrahedral half T
    c4, c3, c2 = rotation(z, math.pi / 2), rotation([1, 1, 1], 2 * math.pi / 3), rotation(z, math.pi)
    # the icosahedral group I of the icosahedron with vertices (0, +-1, +-phi) and cyclic permutations
    golden = (1 + math.sqrt(5)) / 2
    icosahedral = [rotation([0, 1, golden], 2 * math.pi / 5), c3]
    out = {"O(2)": (math.inf, so2 + [flip]), "O": (24, [c4, c3]), "T": (12, [c2, c3]), "I": (60, icosahedral)}
    for n in range(2, l + 2):
        out[f"D{n}"] = (2 * n, [rotation(z, 2 * math.pi / n), flip])
    if l % 2:
        out["O(2)^-"] = (math.inf, so2 + [minus @ flip])  # SO(2) and (-I) times the flips
        out["O^-"] = (24, [c2, c3, minus @ c4])  # T and (-I)(O - T)
        for n in range(2, l + 2):
            cn = rotation(z, 2 * math.pi / n)
            out[f"D{n}^d"] = (4 * n, [cn, flip, minus @ rotation(z, math.pi / n)])  # D_n and (-I)(D_2n - D_n)
            out[f"D{n}^z"] = (2 * n, [cn, minus @ flip])  # Z_n and (-I)(D_n - Z_n)
    return out


@functools.lru_cache(maxsize=None)
def axial_types(l: int) -> tuple[IsotropyType, ...]:
    """The candidate subgroups whose fixed-point space in V_l is one-dimensional and which are the whole
    stabiliser of that vector among the candidates (no candidate of larger order fixes it): the directions along
    which the equivariant branching lemma gives a branch.  Computed once per degree (0.2 s for l = 5; a pattern
    is classified at every point of a path); the vectors are read-only."""
    if l < 1:
        raise InputError(f"degree l = {l}: the isotropy types are for modes l >= 1")
    candidates = _candidates(l)
    found = []
    for name, (order, generators) in candidates.items():
        basis = fixed_space(l, generators)
        if basis.shape[1] != 1:
            continue
        v = basis[:, 0] / np.linalg.norm(basis[:, 0])
        larger = [other for other, (o, gens) in candidates.items() if o > order
                  and all(np.allclose(rotation_matrix(l, g) @ v, v, atol=1e-8) for g in gens)]
        if not larger:
            v.setflags(write=False)
            found.append(IsotropyType(name, tuple(generators), v))
    return tuple(found)


def sphere_rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    """(points, weights) of a product Gauss-Legendre x trapezoid rule on the unit sphere, exact for polynomials
    of degree < 2n (weights sum to 4 pi)."""
    x, w = np.polynomial.legendre.leggauss(n)
    phi = np.arange(2 * n) * math.pi / n
    ct, ph = np.meshgrid(x, phi, indexing="ij")
    st = np.sqrt(1 - ct**2)
    points = np.column_stack([(st * np.cos(ph)).ravel(), (st * np.sin(ph)).ravel(), ct.ravel()])
    return points, (w[:, None] * np.full(2 * n, math.pi / n)[None, :]).ravel()


def field(coefficients: np.ndarray, points: np.ndarray) -> np.ndarray:
    """f(x) = sum_k c_k Y_lk(x) of one degree l (len(coefficients) = 2l + 1) at the points."""
    c = np.asarray(coefficients, dtype=float)
    l = (len(c) - 1) // 2
    if len(c) != 2 * l + 1:
        raise InputError(f"{len(c)} coefficients are not one degree (2l + 1 of them)")
    return real_harmonics(points, l)[:, l * l:] @ c


def shape_invariants(coefficients: np.ndarray) -> tuple[float, float, float]:
    """Rotation-invariant shape measures of a field f of one degree l given by its 2l + 1 coefficients: the
    normalised moments <f^3>/<f^2>^(3/2), <f^4>/<f^2>^2 and <f^6>/<f^2>^3 over the sphere (exact quadrature).
    They tell the axial types of l = 2..6 apart whatever the orientation (for odd l the third moment vanishes,
    and for l = 5 the fourth alone does not separate D2^d from D4^d: the sixth does)."""
    c = np.asarray(coefficients, dtype=float)
    l = (len(c) - 1) // 2
    points, weights = sphere_rule(3 * l + 1)
    f = field(c, points)
    m2, m3, m4, m6 = (float(weights @ f**k) / (4 * math.pi) for k in (2, 3, 4, 6))
    if m2 <= 0:
        raise InputError("a zero field has no shape")
    return m3 / m2**1.5, m4 / m2**2, m6 / m2**3


@functools.lru_cache(maxsize=None)
def type_invariants(l: int) -> Mapping[str, tuple[float, float, float]]:
    """{name: shape invariants} of the axial types of degree l (read-only, computed once per degree: 4.7 ms of the
    5.7 ms of a `type_distances` call for l = 5 were spent recomputing them).  For even l, v and -v are different
    shapes (the third moment changes sign: Y_40 and -Y_40 are poles out and poles in), named name+ (third moment
    >= 0) and name-; for odd l, -I maps v to -v and one name serves."""
    out = {}
    for t in axial_types(l):
        moments = shape_invariants(t.vector)
        if l % 2:
            out[t.name] = moments
        else:
            flipped = (-moments[0], moments[1], moments[2])
            plus, minus = (moments, flipped) if moments[0] >= 0 else (flipped, moments)
            out[f"{t.name}+"], out[f"{t.name}-"] = plus, minus
    return MappingProxyType(out)


def signed_vector(l: int, name: str) -> np.ndarray:
    """The unit vector of V_l of the type `name` of `type_invariants` (for even l, the sign it names)."""
    base = name.rstrip("+-") if l % 2 == 0 else name
    (t,) = [t for t in axial_types(l) if t.name == base]
    if l % 2:
        return t.vector
    third = shape_invariants(t.vector)[0]
    return t.vector if (third >= 0) == name.endswith("+") else -t.vector


def type_distances(coefficients: np.ndarray) -> dict[str, float]:
    """{name: distance} from the field's shape invariants to those of each axial type of its degree
    (`type_invariants`: signed for even degrees)."""
    c = np.asarray(coefficients, dtype=float)
    mine = np.array(shape_invariants(c))
    return {name: float(np.linalg.norm(mine - np.array(v))) for name, v in type_invariants((len(c) - 1) // 2).items()}


def nearest_type(coefficients: np.ndarray) -> tuple[str, float]:
    """(name, distance) of the axial type whose shape invariants are nearest the field's (`type_distances`): what
    an observed pattern is, modulo rotation."""
    distances = type_distances(coefficients)
    name = min(distances, key=distances.get)
    return name, distances[name]
