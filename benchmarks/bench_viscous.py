"""Cost of the viscoelastic histories: a 1000 τ creep of the radial problem (reproduction.physics.history) and one
finite-element ramp (reproduction.fem.axisymmetric.viscous_history).

Bilayer t^d = 0.9, t^e = 0.95, μ^e/μ^d = 1, G^d = G^e = 50.  Radial: one DE branch (μ_1 = 2, τ = 1 s); pressure
control at V̄ = 0.05, P̄ ramped 0 -> 0.12 in 1 s and held to 1000 s; 16 Gauss points per layer; tol 1e-6 and 1e-8.
FE: DE branch (2, 1 s) and coating branch (1, 5 s), P̄ ramped 0 -> 0.12 in 0.5 s at V̄ = 0.05 and held to 2 s,
tol 1e-4, K/μ = 1e3, the coarse and the paper mesh, λ_i against the radial history at tol 1e-8 (8 Gauss points).

`python -m benchmarks bench_viscous [--quick]`: --quick skips the paper mesh.
"""

import os
import sys
import time

import numpy as np

from reproduction.physics import history, viscous
from reproduction.scene import Geometry, Loading, Material


def radial_creep() -> None:
    geometry, material = Geometry(td=0.9, te=0.95), Material(mu_ratio=1.0, Gd=50.0, Ge=50.0)
    model = viscous.Viscoelastic(de=[(2.0, 1.0)])
    points = history.load_history([[0.0, 0.0], [1.0, 0.12], [1000.0, 0.12]])
    for tol in (1e-6, 1e-8):
        start, cpu = time.perf_counter(), time.process_time()
        res = history.integrate(geometry, material, model, Loading(control="P", V=0.05), points, tol=tol, n=16)
        print(f"1000 τ creep, tol {tol:g}: {time.perf_counter() - start:.2f} s wall, {time.process_time() - cpu:.2f} s "
              f"CPU, {res.steps} steps ({res.rejected} rejected), λ_i(1000 s) = {res.lambda_i[-1]:.10f}")


def fem_ramp(meshes, kappa: float = 1e3) -> None:
    """The FE history on each mesh: its cost, and its largest λ_i difference from the radial history beside the
    elastic model's (the mesh's own error) at P̄ = 0.055, V̄ = 0.05 (λ_i = 1.059, the largest the history reaches)."""
    from reproduction.fem.axisymmetric import viscous_history
    from reproduction.fem.axisymmetric.model import BalloonModel, ModelOptions
    from reproduction.fem.axisymmetric.problem import BalloonProblem, ramp
    from reproduction.physics import radial

    geometry, material = Geometry(td=0.9, te=0.95), Material(mu_ratio=1.0, Gd=50.0, Ge=50.0)
    model = viscous.Viscoelastic(de=[(2.0, 1.0)], coating=[(1.0, 5.0)])
    loading = Loading(control="P", V=0.05)
    points = history.load_history([[0.0, 0.0], [0.5, 0.12], [2.0, 0.12]])
    ref = history.integrate(geometry, material, model, loading, points, tol=1e-8, n=8)
    for mesh in meshes:
        elastic = BalloonModel(geometry, material, ModelOptions(mesh=mesh, kappa=kappa))
        problem = BalloonProblem(elastic, "P", track=0)
        ramp(problem, "V", 0.05)
        ramp(problem, "P", 0.055)
        mesh_error = elastic.mean_inner_stretch() - float(radial.equilibria(0.055, 0.05, geometry, material)[0])
        start, cpu = time.perf_counter(), time.process_time()
        res = viscous_history.integrate(geometry, material, model, loading, points, tol=1e-4, mesh=mesh, kappa=kappa)
        error = res.lambda_i - np.interp(res.t, ref.t, ref.lambda_i)
        print(f"FE ramp and creep, {mesh} mesh ({res.dofs} DOFs, K/mu = {kappa:g}): "
              f"{time.perf_counter() - start:.1f} s wall, {time.process_time() - cpu:.1f} s CPU, {res.steps} steps "
              f"({res.rejected} rejected), {res.newton_iterations} Newton iterations; λ_i - radial: largest "
              f"{error[np.argmax(np.abs(error))]:+.2e}, elastic model {mesh_error:+.2e}")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    print(f"load average {os.getloadavg()[0]:.2f}")
    radial_creep()
    fem_ramp(["coarse"] + ([] if "--quick" in argv else ["paper"]))


if __name__ == "__main__":
    main()
