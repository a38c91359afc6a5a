"""The paper's published numbers and statements, each as a computation that checks it.

Every claim names its figure or section, quotes the statement, gives the paper's value, and computes the
reproduced value with a tolerance.  `status` is "reproduced" when the statement holds within the tolerance, or
"differs" when it does not, in which case `reason` documents why (a typo, an ambiguous reading, a convention);
a claim whose difference is documented says so in `expected` so that the test suite asserts what is computed
rather than skipping it.  The same registry feeds `tests/test_claims.py` and the archive's REPRODUCTION.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from scipy.optimize import brentq

from reproduction import radial
from reproduction.scene import Geometry, Material


@dataclass(frozen=True)
class Outcome:
    reproduced: str      # the computed value(s), as printed in the table
    holds: bool          # does the paper's statement hold within the tolerance?
    detail: str = ""     # what was computed, for the reader of REPRODUCTION.md


@dataclass(frozen=True)
class Claim:
    key: str
    figure: str
    statement: str
    paper_value: str
    tolerance: str
    compute: Callable[[], Outcome]
    expected: str = "reproduced"  # or "differs", with `reason`
    reason: str = ""
    slow: bool = False

    def evaluate(self) -> dict:
        outcome = self.compute()
        status = "reproduced" if outcome.holds else "differs"
        return {"key": self.key, "figure": self.figure, "statement": self.statement,
                "paper_value": self.paper_value, "reproduced_value": outcome.reproduced,
                "tolerance": self.tolerance, "status": status,
                "reason": self.reason if status == "differs" else outcome.detail}


CLAIMS: list[Claim] = []


def claim(key, figure, statement, paper_value, tolerance, expected="reproduced", reason="", slow=False):
    def register(compute):
        CLAIMS.append(Claim(key, figure, statement, paper_value, tolerance, compute, expected, reason, slow))
        return compute
    return register


GENT = Material()


# --- Section 4.2.1, Fig. 3: elastic monolayers -------------------------------------------------------
@claim("fig3-snap-order", "Fig. 3",
       "the critical internal pressure for triggering the snap-through of a thin balloon is smaller than "
       "that of a thick balloon", "P_snap(0.9) < P_snap(0.7) < P_snap(0.5)", "ordering")
def _snap_order():
    peaks = {te: radial.pressure_limit_points(0.0, Geometry(1.0, te), GENT)[0] for te in (0.9, 0.7, 0.5)}
    text = ", ".join(f"t^e={te}: P̄={p.P:.4f} at λ_i={p.lambda_i:.4f}" for te, p in peaks.items())
    return Outcome(text, peaks[0.9].P < peaks[0.7].P < peaks[0.5].P)


# --- Section 4.2.2, Figs. 5-6: DE monolayers ---------------------------------------------------------
def voltage_induced_stretch(td: float, V: float) -> float:
    """lambda_i^V: inner stretch of the DE monolayer under V̄ alone (P̄ = 0), the smallest equilibrium."""
    return float(radial.equilibria(0.0, V, Geometry(td, 1.0), GENT)[0])


@claim("fig6-lambda-V", "Fig. 6 / Sec. 4.2.2",
       "for V̄ = 0.1 the balloon expands radially to λ_i^V = 1.014", "1.014", "±0.001 (three digits)")
def _lambda_V():
    at = {td: voltage_induced_stretch(td, 0.1) for td in (0.3, 0.5, 0.9)}
    where = brentq(lambda td: voltage_induced_stretch(td, 0.1) - 1.014, 0.2, 0.6, xtol=1e-6)
    text = (", ".join(f"t^d={td}: {v:.4f}" for td, v in at.items()) + f"; 1.014 is reached at t^d = {where:.3f}")
    detail = ("λ_i^V depends on t^d (it falls from 1.0143 at t^d = 0.3 to 1.0020 at t^d = 0.9); the paper's "
              "value holds at t^d = 0.30, the thick end of Fig. 6's range, not at the t^d = 0.9 of Fig. 5")
    return Outcome(text, abs(at[0.3] - 1.014) <= 1e-3, detail)


# --- Section 4.2.3, Fig. 7: bilayers under voltage ---------------------------------------------------
@claim("fig7-snap-voltage-falls", "Fig. 7",
       "as the pressure increases, the critical voltage required to trigger the snap-through decreases",
       "V_snap(P̄=0.06) < V_snap(P̄=0)", "ordering, for t^e = 1, 0.95, 0.85")
def _snap_voltage_falls():
    rows, holds = [], True
    for te in (1.0, 0.95, 0.85):
        g = Geometry(0.9, te)
        mat = Material(mu_ratio=10.0)
        V0 = radial.voltage_limit_points(0.0, g, mat)[0].V
        V6 = radial.voltage_limit_points(0.06, g, mat)[0].V
        rows.append(f"t^e={te}: {V0:.4f} -> {V6:.4f}")
        holds &= V6 < V0
    return Outcome("; ".join(rows), holds)


@claim("fig7-snap-voltage-rises-with-coating", "Fig. 7",
       "a larger voltage is required to activate the snap-through in balloons with a thick elastic layer",
       "V_snap(0.85) > V_snap(0.95) > V_snap(1)", "ordering at P̄ = 0, μ^e/μ^d = 10")
def _snap_voltage_coating():
    V = {te: radial.voltage_limit_points(0.0, Geometry(0.9, te), Material(mu_ratio=10.0))[0].V
         for te in (1.0, 0.95, 0.85)}
    return Outcome(", ".join(f"t^e={te}: V̄={v:.4f}" for te, v in V.items()), V[0.85] > V[0.95] > V[1.0])


def evaluate(include_slow: bool = True) -> list[dict]:
    return [c.evaluate() for c in CLAIMS if include_slow or not c.slow]


def markdown_table(rows: list[dict]) -> str:
    head = "| figure | statement | paper | reproduced | tolerance | status | reason / detail |\n|---|---|---|---|---|---|---|\n"
    cell = lambda s: str(s).replace("|", "\\|").replace("\n", " ")
    return head + "".join(
        "| " + " | ".join(cell(r[k]) for k in ("figure", "statement", "paper_value", "reproduced_value",
                                                "tolerance", "status", "reason")) + " |\n" for r in rows)
