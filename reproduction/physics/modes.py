"""The incremental mode of a bifurcation through the wall (eq. `incremental-solution`): the null vector of the
interface condition Z^e - Z^d (eq. `bifurcation-equation`), carried into each layer by the impedance sweeps of
`reproduction.physics.impedance`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import legendre

from reproduction.errors import InputError
from reproduction.physics import controls, stroh
from reproduction.physics.impedance import (
    LayerSweep,
    WallStates,
    impedance_trace,
    index_sets,
    interface_matrices,
    layer_sweep,
    translation_complement,
)

__all__ = ["ModeShape", "displacements_backward", "mode_at", "mode_shape", "wall_mode"]


def displacements_backward(sweep: LayerSweep, Z0, U_end):
    """U at the step nodes of a layer from its value at the far end, U_k = (Φ11 + Φ12 Z_k)^-1 U_{k+1}."""
    Z = impedance_trace(sweep.propagators, Z0)[0]
    k = Z0.shape[-1]
    phi = sweep.propagators[0]
    out = [U_end]
    for j in range(phi.shape[0] - 1, -1, -1):
        N = phi[j, :k, :k] + phi[j, :k, k:] @ Z[j]
        out.append(np.linalg.solve(N, out[-1]))
    return np.exp(sweep.x[0, ::2]), np.array(out[::-1])


def wall_mode(states: WallStates, m: int, electrical: str = "grounded-interface") -> tuple[dict, float]:
    """The incremental solution of mode m through each layer of a single state (states.size == 1), normally at
    λ_i^c(m): the interface vector is the null vector of Z^e - Z^d (without the translation for m = 1), carried
    into each layer by `displacements_backward`.  Returns ({layer: (r ascending, U (n, k))}, interface
    residual |(Z^e - Z^d) U(r_m)| / (|Z^e - Z^d| |U(r_m)|), small at a true root)."""
    if states.size != 1:
        raise InputError(f"mode_shape takes one state, got {states.size}")
    if m < 1:
        raise InputError(f"mode_shape: mode m = {m} must be >= 1")
    face = interface_matrices(states, m, electrical)
    u_idx = face.u_indices
    A = (face.Ze - face.Zd)[0]
    basis = translation_complement(u_idx) if m == 1 else np.eye(len(u_idx))
    _, sing, vt = np.linalg.svd(A @ basis)
    u_m = basis @ vt[-1]
    residual = float(np.linalg.norm(A @ u_m) / np.linalg.norm(A))
    M = np.full(1, float(stroh.legendre_factor(m)))
    de_idx, el_idx = index_sets(states, m, electrical)
    layers = {}
    if states.has_de_layer:
        sweep = layer_sweep(states, M, "de", de_idx)
        layers["de"] = displacements_backward(sweep, stroh.inner_impedance(M, states.P, de_idx), u_m)
    if states.has_elastic_layer:
        sweep = layer_sweep(states, M, "elastic", el_idx)
        k_e = len(el_idx) // 2
        u_e = u_m[[u_idx.index(i) for i in el_idx[:k_e]]]
        r, U = displacements_backward(sweep, np.zeros((1, k_e, k_e)), u_e)
        layers["elastic"] = (r[::-1], U[::-1])  # integrated from r_o inwards
    return layers, residual


@dataclass(frozen=True)
class ModeShape:
    """The incremental displacement of one mode through the wall at a bifurcation (eq. `incremental-solution`):
    u̇_r = U_r(r) P_m(cos θ), u̇_θ = U_θ(r)/M dP_m(cos θ)/dθ, per layer ("de", "elastic") on the current radii
    (ascending), normalised to max |U| = 1 and signed so that U_r > 0 at the inner face.
    `interface_residual` = |(Z^e - Z^d) U(r_m)| / (|Z^e - Z^d| |U(r_m)|): small at a true root."""

    m: int
    r: dict
    U_r: dict
    U_theta: dict
    r_i: float
    r_m: float
    r_o: float
    interface_residual: float

    def displacement(self, layer: str, theta):
        """(r, u_r, u_θ) on the grid radii × theta of one layer."""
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


def mode_shape(states: WallStates, m: int, electrical: str = "grounded-interface") -> ModeShape:
    """The mode of `wall_mode` of a single state, per layer, normalised to max |U| = 1, U_r(r_i) > 0."""
    layers, residual = wall_mode(states, m, electrical)
    r = {k: v[0] for k, v in layers.items()}
    Ur = {k: v[1][:, 0] for k, v in layers.items()}
    Ut = {k: v[1][:, 1] for k, v in layers.items()}
    scale = max(np.max(np.hypot(Ur[k], Ut[k])) for k in Ur)
    sign = np.sign(Ur[next(iter(Ur))][0]) or 1.0
    norm = lambda d: {k: v * sign / scale for k, v in d.items()}
    return ModeShape(int(m), r, norm(Ur), norm(Ut), float(states.r_i[0]), float(states.r_m[0]), float(states.r_o[0]),
                     residual)


def mode_at(scene, side: str, point: dict) -> ModeShape:
    """The mode shape at a threshold {m, lambda_i} of the scene's path on `side` (a cheap reconstruction)."""
    path = controls.scene_path(scene, side)
    return mode_shape(path.states(np.array([point["lambda_i"]])), point["m"], scene.stability.electrical)
