"""What `python -m reproduction run SCENE --out DIR` leaves in DIR: the answers, their data, the scene, a report.

* `scene.toml`: the scene that ran (every default written out, so the run can be repeated exactly);
* `results.json`: every answer in full (JSON; a number not found is null, with a reason beside it);
* one CSV per table (`# key = value` parameter lines, a header, rows): `fundamental.csv` (the loading curve,
  without the stretches where no real load holds the state),
  `limit_points.csv`, `stability-<side>.csv` (the first root of every mode), `fem-<side>.csv` (the points of the
  finite-element branch), `postbuckling-<side>.csv` (one row per branch; each branch's own CSV is in the store),
  `which_branch-<side>.csv` (one row per imperfect 3D balloon: its limit point and the pattern it ends in),
  `which_branch_barriers-<side>.csv` (the barriers of their snaps at common loads) and
  `which_branch_axisymmetric-<side>.csv` (the axisymmetric types against the axisymmetric model);
* `report.md`: one section per ask with its numbers and its figure (`figures/<ask>.png`, drawn by
  `python -m figures.report DIR` in its own process: this package does no plotting);
* `store/`: the results store of the run (a rerun reads it back instead of recomputing).
"""

from __future__ import annotations

import json
from pathlib import Path

from reproduction.files import atomic_write, write_csv
from reproduction.pipeline import physics_answer
from reproduction.scene import Scene

ASK_FIGURES = {"fundamental": "the loading curve: the stepped load against the inner hoop stretch λ_i, with its limit "
                          "points (•, snap-through) and stability thresholds (× in compression, ■ in extension)",
           "stability": "λ_i at the first bifurcation of each mode m along each side of the path; ★ the threshold, "
                        "open triangles the modes without a root in range, dotted the surface (m → ∞) limit",
           "fem": "the finite-element fundamental branch (mean λ_i) and its bifurcations (×)",
           "postbuckling": "the post-buckling branches, P̄ against the signed amplitude A of the outer surface; × the "
                           "impedance threshold P̄_c"}

#: What the symbols of a report mean (Section 2 of the paper).
SYMBOLS = ("Symbols: λ_i = r_i/R_i, λ_m = r_m/R_m, λ_o = r_o/R_o the hoop stretches of the inner, interface and "
           "outer surfaces; t^d = R_i/R_m and t^e = R_m/R_o the radius ratios of the DE and the elastic layer "
           "(t^d = 1: no DE layer, t^e = 1: no elastic layer); μ^d, μ^e the shear moduli and G^d, G^e the Gent "
           "parameters of the layers; P̄ = P/μ^d the pressure, V̄ = V √(ε/μ^d)/(R_m − R_i) the voltage, Q̄ the "
           "charge, Ē the field at the inner electrode; m the mode number of a bifurcation (Legendre degree); A the "
           "amplitude of the buckled shape on the outer surface, over R_o, signed by the imperfection.")
#: Numbers smaller than this in magnitude are round-off of a zero and are written as 0.
ROUND_OFF = 1e-12


def _fmt(x) -> str:
    if x is None:
        return "—"
    if isinstance(x, float):
        return "0" if abs(x) < ROUND_OFF else f"{x:.6g}"
    return str(x)


_LOADS = {"P": "P̄", "V": "V̄", "Q": "Q̄", "gas": "n̄", "volume": "v̄_cav"}


def _mode_list(ms: list[int]) -> str:
    """Mode numbers as ranges: [1, 2, 3, 5] -> "1-3, 5"."""
    runs, start = [], None
    for k, m in enumerate(ms):
        start = m if start is None else start
        if k + 1 == len(ms) or ms[k + 1] != m + 1:
            runs.append(f"{start}" if start == m else f"{start}-{m}")
            start = None
    return ", ".join(runs)


def markdown_table(rows: list[dict], columns: list[str] | None = None) -> str:
    """A markdown table of `rows` in `columns` (None: every key of the rows, in order of appearance)."""
    columns = columns or list(dict.fromkeys(k for r in rows for k in r))
    head = "| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n"
    return head + "".join("| " + " | ".join(_fmt(r.get(c)) for c in columns) + " |\n" for r in rows)


def _scene_summary(scene: Scene) -> str:
    g, m, ld = scene.geometry, scene.material, scene.loading
    fixed = f"V̄ = {ld.V:g} fixed, P̄ stepped" if ld.control == "P" else f"P̄ = {ld.P:g} fixed, V̄ stepped"
    p = physics_answer(scene)
    return (f"t^d = {g.td:g}, t^e = {g.te:g}, μ^e/μ^d = {m.mu_ratio:g}, G^d = {m.Gd:g}, G^e = {m.Ge:g} "
            f"({m.model}); {fixed}; side: {ld.side}.  Layers present: {', '.join(p['layers'])}; electric field: "
            f"{'yes' if p['electric_field'] else 'no'}; solvers: {', '.join(p['solvers'])}.")


def which_branch_rows(answer: dict) -> list[dict]:
    """One row per imperfect balloon of a `which_branch` answer (one side): the imperfection, the limit point
    (P̄, P̄/P̄_c, A), where the path ended and in which pattern, and the unstable directions there."""
    P_c = answer["detection"]["P"]
    paths = [(name, p) for name, p in answer["typed"].items()]
    paths += [(f"seed {k}", p) for k, p in enumerate(answer["random"], 1)]
    return [{"imperfection": name, "limit_P": p["limit"]["P"], "limit_P_over_P_c": p["limit"]["P"] / P_c,
             "limit_A": p["limit"]["A"], "end_A": p["A"], "end_pattern": p["type"],
             "end_pattern_distance": p["type_distance"], "unstable_at_end": p["stability_end"]["n_unstable"]}
            for name, p in paths]


def which_branch_barrier_rows(answer: dict) -> list[dict]:
    """One row per imperfect balloon: the barrier of its snap (saddle less stable state, mu^d R_o^3) at each of
    the common loads of a `which_branch` answer, or why there is none (a path without a limit point)."""
    found = answer.get("barriers") or {}
    columns = [f"barrier at P̄ = {P:.6g}" for P in found.get("P", [])]
    return [{"imperfection": name, **(dict(zip(columns, values)) if isinstance(values, list) else
                                      {"no barrier": values})}
            for name, values in found.get("barrier", {}).items()]


def which_branch_axisymmetric_rows(answer: dict) -> list[dict]:
    """One row per axisymmetric type of a `which_branch` answer: the knock-down of its limit load in 3D and in
    the axisymmetric model with the same imperfection (each over its own threshold), and the largest difference
    of P̄/P̄_c between them at equal A past the limit point."""
    return [{"type": name, "knockdown_3d": c["knockdown_3d"], "knockdown_axisymmetric": c["knockdown"],
             "largest_difference_at_equal_A": max(abs(a - b) for a, b in zip(c["P_over_P_c_3d"], c["P_over_P_c"])),
             "A_from": c["A"][0], "A_to": c["A"][-1]}
            for name, c in (answer.get("axisymmetric") or {}).items()]


def _section(ask: str, answer: dict) -> str:
    lines = [f"## {ask}\n"]
    if ask == "fundamental":
        if "solutions" in answer:
            loads = ", ".join(f"{_LOADS.get(k, k)} = {_fmt(float(v))}" for k, v in answer.items() if k in _LOADS)
            lines.append(f"Equilibria at {loads}:\n")
            lines.append(markdown_table(answer["solutions"], ["lambda_i", "lambda_m", "lambda_o", "P", "V"]))
        else:
            lines.append(markdown_table([answer], ["lambda_i", "lambda_m", "lambda_o", "P", "V"]))
        if answer.get("note"):
            lines.append(f"**Where the path starts, not a load asked:** {answer['note']}.\n")
        lines.append("Loading curve: `fundamental.csv` (the stretches where no real load holds the state are left "
                     "out).\n")
    elif ask == "history":
        where = (f"{answer['quadrature']} Gauss points per layer" if "quadrature" in answer
                 else f"finite elements, {answer['mesh']} mesh, {answer['dofs']} DOFs")
        lines.append(f"{answer['steps']} steps (tol {answer['tol']:g}, {where}); the time series: `history.csv`.\n")
        lines.append(markdown_table([answer["final"]]))
        lines.append(markdown_table(answer["events"]) if answer["events"] else "No event along the history.\n")
    elif ask == "limit_points":
        if answer["limit_points"]:
            lines.append(markdown_table(answer["limit_points"], ["kind", "lambda_i", "P", "V"]))
            if "snap" in answer:
                s = answer["snap"]
                load = f"{_LOADS.get(answer['control'], answer['control'])} = {_fmt(s['load'])}"
                lines.append(f"Snap-through from λ_i = {_fmt(s['from'])} to {_fmt(s['to'])} at {load}.\n"
                             if s["to"] is not None else
                             f"Snap-through from λ_i = {_fmt(s['from'])} at {load}, to no state: {s['reason']}.\n")
        else:
            lines.append(answer["reason"] + "\n")
    elif ask == "stability":
        for side, a in answer.items():
            c = a["critical"]
            reading = f", {a['electrical']} reading" if a.get("electrical") else ", no electric field"
            lines.append(f"**{side}** (λ_i from {a['start']:.6g} to {a['end']:.6g}{reading}): "
                         + (f"first bifurcation m = {c['m']} at λ_i = {c['lambda_i']:.8g}, P̄ = {_fmt(c['P'])}, "
                            f"V̄ = {_fmt(c['V'])}." if c else a["reason"] + ".") + "\n")
            if a.get("note"):
                lines.append(f"**Not the whole answer:** {a['note']}.\n")
            s = a.get("surface_limit")
            if s is not None:
                lines.append(f"Surface (half-space, m → ∞) limit: λ_i = {s['lambda_i']:.6g}, P̄ = {_fmt(s['P'])}, "
                             f"V̄ = {_fmt(s['V'])}.\n")
            missing = [p["m"] for p in a["modes"] if p["lambda_i"] is None]
            if missing:
                lines.append(f"No root in range for m = {_mode_list(missing)}.\n")
            found = [p for p in a["modes"] if p["lambda_i"] is not None]
            lines.append(markdown_table(found, ["m", "lambda_i", "P", "V"]) if found else "No mode bifurcates.\n")
    elif ask == "fem":
        for side, a in answer.items():
            first = a.get("first")
            lines.append(f"**{side}** ({a['dofs']} DOFs, mesh {a['mesh']}, {a['seconds']:.1f} s, {a['status']}): "
                         + (f"first bifurcation m = {first['m']} at λ_i = {first['lambda_i']:.6g}"
                            if first else a.get("reason", "no bifurcation")) + ".\n")
            if a["bifurcations"]:
                lines.append(markdown_table(a["bifurcations"], ["m", "lambda_i", "P", "V"]))
            if a["folds"]:
                lines.append("Folds:\n\n" + markdown_table(a["folds"], ["lambda_i", "P", "V"]))
    elif ask == "postbuckling":
        for side, a in answer.items():
            lines.append(f"**{side}**: impedance threshold m = {a['m']} at P̄_c = {a['P_c']:.6g}; {a['dofs']} DOFs.\n")
            lines.append(markdown_table(a["branches"], ["branch", "status", "points", "departure_P", "departure_offset",
                                                "max_abs_A"]))
    elif ask == "which_branch":
        for side, a in answer.items():
            d, verdict = a["detection"], a["verdict"]
            lines.append(f"**{side}** ({a['dofs']} DOFs, mesh {a['mesh']}; computed in {a['seconds']:.0f} s, of a "
                         f"resumed study only what it lacked): the 3D crossing "
                         f"m = {d['m']} ({d['multiplicity']} eigenvalues) at P̄_c = {d['P']:.6g}; imperfection RMS "
                         f"{a['imperfection']:g}. Lowest limit load: {verdict['lowest_limit_load']}; "
                         "turning below P̄_c (they "
                         f"snap): {', '.join(verdict.get('limit_below_threshold', [])) or '(none)'}; the random "
                         f"imperfections end in {', '.join(verdict['taken']) or '(none followed)'}.\n")
            lines.append(markdown_table(which_branch_rows(a), ["imperfection", "limit_P", "limit_P_over_P_c", "limit_A",
                                                       "end_pattern", "end_pattern_distance", "unstable_at_end"]))
            barriers = which_branch_barrier_rows(a)
            if barriers:
                lines.append("Barriers of the snap at common loads (μ^d R_o^3):\n")
                lines.append(markdown_table(barriers))
            compared = which_branch_axisymmetric_rows(a)
            if compared:
                lines.append("Against the axisymmetric model with the same imperfection:\n")
                lines.append(markdown_table(compared))
    if ask in ASK_FIGURES:
        lines.append(f"![{ASK_FIGURES[ask]}](figures/{ask}.png)\n")
    return "\n".join(lines)


def tables(answers: dict) -> dict[str, list[dict]]:
    """The CSV tables of the answers: {file stem: rows}."""
    out = {}
    if "fundamental" in answers:  # rows where no real load holds λ_i (every state value null) are left out
        c = answers["fundamental"]["curve"]
        rows = [dict(zip(c, values)) for values in zip(*c.values())]
        out["fundamental"] = [r for r in rows if any(v is not None for k, v in r.items() if k != "lambda_i")]
    if "limit_points" in answers:
        out["limit_points"] = answers["limit_points"]["limit_points"]
    if "history" in answers:
        series = answers["history"]["series"]
        out["history"] = [dict(zip(series, values)) for values in zip(*series.values())]
    for side, a in answers.get("stability", {}).items():
        out[f"stability-{side}"] = a["modes"]
    for side, a in answers.get("fem", {}).items():
        out[f"fem-{side}"] = [{k: v for k, v in p.items() if not isinstance(v, dict)} for p in a.get("points", [])]
    for side, a in answers.get("postbuckling", {}).items():
        out[f"postbuckling-{side}"] = [{k: v for k, v in b.items() if not isinstance(v, dict)} for b in a["branches"]]
    for side, a in answers.get("which_branch", {}).items():
        out[f"which_branch-{side}"] = which_branch_rows(a)
        for stem, rows in (("barriers", which_branch_barrier_rows(a)),
                           ("axisymmetric", which_branch_axisymmetric_rows(a))):
            if rows:
                out[f"which_branch_{stem}-{side}"] = rows
    return out


def write(out: Path, scene: Scene, answers: dict) -> None:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write(out / "scene.toml", lambda tmp: Path(tmp).write_text(scene.to_toml(), encoding="utf-8"))
    text = json.dumps(answers, indent=1, allow_nan=False)
    atomic_write(out / "results.json", lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    parameters = {"scene": scene.name, "td": scene.geometry.td, "te": scene.geometry.te,
                  "mu_ratio": scene.material.mu_ratio, "control": scene.loading.control, "V": scene.loading.V,
                  "P": scene.loading.P}
    for stem, rows in tables(answers).items():
        write_csv(out / f"{stem}.csv", rows, parameters)
    body = [f"# {scene.name or 'Scene'}\n", _scene_summary(scene) + "\n", SYMBOLS + "\n"]
    body += [_section(ask, answers[ask]) for ask in scene.asks]
    body.append("Files: `scene.toml` (the scene that ran), `results.json` (every answer), the CSVs above, "
                f"`store/` (kept results; a rerun reads them back).  Numbers below {ROUND_OFF:g} in magnitude are "
                "round-off of zero and are written as 0.\n")
    atomic_write(out / "report.md", lambda tmp: Path(tmp).write_text("\n".join(body), encoding="utf-8"))
