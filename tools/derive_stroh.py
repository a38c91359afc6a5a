"""Independent symbolic re-derivation of the Stroh matrix of `reproduction.physics.stroh` (sympy).

Nothing of the hand derivation (docs/incremental.md) is reused: the increments of the nominal stress and of
the Lagrangian field are obtained by differentiating S = ∂W/∂F - p F^-1 and E_L = ∂W/∂D_L of the Gent ideal
dielectric (eq. `energy`) along F(t) = (I + tH) F, D_L(t) = D_L + t F^-1 Ḋ, p(t) = p + t ṗ, and pushed forward
(Ṡ0 = F Ṡ, Ė0 = F^-T Ė_L, eq. `incremental-constitive`).  The field equations (eqs.
`eq:incremental_equilibrium1`-`3`, `incremental-incompressibility1`) are written in spherical components
with the ansatz of eq. `incremental-solution` for an explicit Legendre polynomial P_m, evaluated at a
numerical θ, and solved for the r-derivatives; the Stroh matrix follows as the Jacobian of r dη/dr with
respect to η and is compared with `reproduction.physics.stroh.stroh_matrix` at the same base values.

Run: python3 tools/derive_stroh.py   (prints the largest entrywise difference per test point)
"""

from __future__ import annotations

import sys

import numpy as np
import sympy as sp


def constitutive_increments(lam, d, p, mu, gent, eps):
    """(Ṡ0 as a function of H, Ḋ, ṗ; Ė0 likewise) for the base F = diag(λ^-2, λ, λ), D = (d, 0, 0)."""
    F = sp.Matrix(3, 3, sp.symbols("F0:9"))
    DL = sp.Matrix(sp.symbols("DL0:3"))
    C = F.T * F
    I1 = C.trace()
    I5 = (DL.T * C * DL)[0]
    gent_term = -mu * gent / 2 * sp.log(1 - (I1 - 3) / gent) if gent != sp.oo else mu / 2 * (I1 - 3)
    W = gent_term + I5 / (2 * eps)
    dW_dF = sp.Matrix(3, 3, lambda i, a: sp.diff(W, F[i, a]))       # entry (i, α) = ∂W/∂F_iα
    E_L = sp.Matrix([sp.diff(W, DL[a]) for a in range(3)])
    t = sp.Symbol("t")
    H = sp.Matrix(3, 3, sp.symbols("H0:9"))
    Ddot = sp.Matrix(sp.symbols("Dd0:3"))
    pdot = sp.Symbol("pdot")
    F0 = sp.diag(lam**-2, lam, lam)
    DL0 = sp.Matrix([lam**2 * d, 0, 0])
    Ft = (sp.eye(3) + t * H) * F0
    DLt = DL0 + t * F0.inv() * Ddot
    subs = {**{F[i]: Ft[i] for i in range(9)}, **{DL[i]: DLt[i] for i in range(3)}}
    S_t = dW_dF.T.subs(subs) - (p + t * pdot) * Ft.inv()             # S_αi = ∂W/∂F_iα - p F^-1_αi
    S_dot = S_t.diff(t).subs(t, 0)
    E_dot = E_L.subs(subs).diff(t).subs(t, 0)
    return (F0 * S_dot, F0.inv().T * E_dot), (H, Ddot, pdot)


def derived_stroh(m, lam, d, p, mu, gent, eps, r0=1.3, theta0=0.7):
    """The 6x6 Stroh matrix at one point, derived as described in the module docstring."""
    (S0, E0), (H, Ddot, pdot) = constitutive_increments(lam, d, p, mu, gent, eps)
    th = sp.Symbol("theta")
    M = sp.sqrt(m * (m + 1))
    P = sp.legendre(m, sp.cos(th))
    dP = sp.diff(P, th)
    U, V, Dl, Phi, Sig, Sigt = sp.symbols("U V Delta Phi Sigma Sigma_t")
    U1, V1, Dl1, Phi1, Sig1, Sigt1, Pi, Dlt = sp.symbols("U1 V1 Delta1 Phi1 Sigma1 Sigma_t1 Pi Delta_t")
    r = sp.Float(r0)
    cot = sp.cos(th) / sp.sin(th)
    # displacement gradient in (r, θ, ψ) components (the paper's H = grad u̇), u_r = U P, u_θ = V/M dP/dθ
    grad = sp.Matrix([[U1 * P, (U * dP - V / M * dP) / r, 0],
                      [V1 / M * dP, (U * P + V / M * sp.diff(dP, th)) / r, 0],
                      [0, 0, (U * P + V / M * dP * cot) / r]])
    fields = {**{H[i]: grad[i] for i in range(9)}, Ddot[0]: Dl * P, Ddot[1]: Dlt / M * dP, Ddot[2]: 0,
              pdot: Pi * P}
    s = S0.subs(fields)                     # s[j, i]: component i of the traction on the surface normal to j
    e = E0.subs(fields)
    eqs = [grad.trace(),
           e[0] + Phi1 * P,                                            # Ė0 = -grad φ̇, φ̇ = Φ P
           e[1] + Phi * dP / r,
           Dl1 * P + 2 * Dl * P / r + (sp.diff(Dlt / M * dP, th) + cot * Dlt / M * dP) / r,   # div Ḋ0
           s[0, 0] - Sig * P,                                          # traction amplitudes
           s[0, 1] - Sigt / M * dP,
           # div Ṡ0 (on the first index) in spherical components, axisymmetric
           Sig1 * P + sp.diff(s[1, 0], th) / r + (2 * s[0, 0] - s[1, 1] - s[2, 2] + s[1, 0] * cot) / r,
           Sigt1 / M * dP + sp.diff(s[1, 1], th) / r + ((s[1, 1] - s[2, 2]) * cot + s[1, 0] + 2 * s[0, 1]) / r]
    eqs = [sp.expand(q.subs(th, theta0).evalf()) for q in eqs]
    sol = sp.solve(eqs, [U1, V1, Dl1, Phi1, Sig1, Sigt1, Pi, Dlt], dict=True)[0]
    w, s1, s2 = sp.symbols("w s1 s2")
    back = {Dl: w / r, Sig: s1 / r, Sigt: s2 / r}
    r_deta = [r * sol[U1], r * sol[V1], r * (Dl + r * sol[Dl1]), r * (Sig + r * sol[Sig1]),
              r * (Sigt + r * sol[Sigt1]), r * sol[Phi1]]
    eta = [U, V, w, s1, s2, Phi]
    rows = [sp.expand(q.subs(back)) for q in r_deta]
    return np.array([[float(sp.diff(q, v)) for v in eta] for q in rows])


def check_spherical_operators(point=(0.9, 0.4, 1.1)):
    """The spherical-component formulas used above (grad of u̇, div of Ḋ0, first-index div of Ṡ0, for
    ψ-independent components with u_ψ = 0) against Cartesian differentiation; returns the largest error."""
    x, y, z = sp.symbols("x y z", real=True)
    r = sp.sqrt(x**2 + y**2 + z**2)
    th = sp.acos(z / r)
    e_r = sp.Matrix([x, y, z]) / r
    rho = sp.sqrt(x**2 + y**2)
    e_t = sp.Matrix([x * z / (r * rho), y * z / (r * rho), -rho / r])
    e_p = sp.Matrix([-y / rho, x / rho, 0])
    R_, T_ = sp.symbols("R_ T_")
    polys = [R_**2 * sp.cos(T_) + R_, R_ * sp.sin(T_)**2, R_**3 * sp.cos(2 * T_), sp.sin(T_) * R_,
             R_ * sp.cos(T_)**3, R_**2 * sp.sin(T_) * sp.cos(T_)]
    f = [q.subs({R_: r, T_: th}) for q in polys]
    at = dict(zip((x, y, z), point))
    X = [x, y, z]
    err = []
    # vector u = f0 e_r + f1 e_θ: grad u in spherical components vs the paper's H
    u = f[0] * e_r + f[1] * e_t
    grad_c = sp.Matrix(3, 3, lambda i, j: sp.diff(u[i], X[j]))
    basis = [e_r, e_t, e_p]
    comp = lambda A, a, b: (basis[a].T * A * basis[b])[0]
    ur, ut = polys[:2]
    H = [[sp.diff(ur, R_), (sp.diff(ur, T_) - ut) / R_, 0],
         [sp.diff(ut, R_), (ur + sp.diff(ut, T_)) / R_, 0],
         [0, 0, (ur + ut * sp.cos(T_) / sp.sin(T_)) / R_]]
    r0, t0 = float(r.subs(at)), float(th.subs(at))
    for a in range(3):
        for b in range(3):
            exact = float(comp(grad_c, a, b).subs(at))
            formula = float(sp.sympify(H[a][b]).subs({R_: r0, T_: t0}))
            err.append(abs(exact - formula))
    # tensor σ with components σ_rr, σ_rθ, σ_θr, σ_θθ, σ_ψψ
    srr, srt, str_, stt, spp = f[0], f[1], f[2], f[3], f[4]
    sig = (srr * e_r * e_r.T + srt * e_r * e_t.T + str_ * e_t * e_r.T + stt * e_t * e_t.T + spp * e_p * e_p.T)
    div_c = sp.Matrix([sum(sp.diff(sig[j, i], X[j]) for j in range(3)) for i in range(3)])
    P = dict(zip(("rr", "rt", "tr", "tt", "pp"), polys[:5]))
    cot = sp.cos(T_) / sp.sin(T_)
    div_r = sp.diff(P["rr"], R_) + sp.diff(P["tr"], T_) / R_ + (2 * P["rr"] - P["tt"] - P["pp"] + P["tr"] * cot) / R_
    div_t = sp.diff(P["rt"], R_) + sp.diff(P["tt"], T_) / R_ + ((P["tt"] - P["pp"]) * cot + P["tr"] + 2 * P["rt"]) / R_
    for vec, formula in ((e_r, div_r), (e_t, div_t)):
        err.append(abs(float((vec.T * div_c)[0].subs(at)) - float(formula.subs({R_: r0, T_: t0}))))
    # vector D = f0 e_r + f1 e_θ: div
    div_v = sum(sp.diff(u[i], X[i]) for i in range(3))
    formula = sp.diff(ur, R_) + 2 * ur / R_ + (sp.diff(ut, T_) + ut * cot) / R_
    err.append(abs(float(div_v.subs(at)) - float(formula.subs({R_: r0, T_: t0}))))
    return max(err)


def main() -> int:
    sys.path.insert(0, ".")
    ops = check_spherical_operators()
    print(f"spherical grad/div formulas vs Cartesian differentiation: max error {ops:.2e}")
    from reproduction.physics.stroh import gent_response, stroh_matrix

    worst = 0.0
    for m, lam, d, p, mu, gent in [(3, 1.3, 0.4, 0.7, 1.0, 97.2), (2, 0.8, -0.6, 1.9, 1.0, 30.0),
                                   (5, 1.7, 0.9, -0.4, 1.0, sp.oo), (4, 0.9, 0.0, 1.2, 10.0, 97.2)]:
        G_sym = derived_stroh(m, sp.Float(lam), sp.Float(d), sp.Float(p), mu, gent if gent == sp.oo else
                              sp.Float(gent), 1)
        f1, _ = gent_response(lam, mu, float(gent))
        trr = f1 * lam**-4 + d**2 - p
        G_num = stroh_matrix(np.sqrt(m * (m + 1)), lam, d, trr, mu, float(gent))
        diff = np.abs(G_sym - G_num).max() / np.abs(G_num).max()
        worst = max(worst, diff)
        print(f"m={m} λ={lam} D_r={d} p={p} μ={mu} G={gent}: max |G_sympy - G_numpy| / max|G| = {diff:.2e}")
    return 0 if worst < 1e-10 and ops < 1e-12 else 1


if __name__ == "__main__":
    sys.exit(main())
