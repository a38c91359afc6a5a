"""The table of a which-branch study read from the paths its results store keeps, finished or not.

    python scripts/which_branch_table.py STORE [--csv FILE]    (STORE: OUT/store, or a folder of its pieces)

A study (`python -m reproduction run SCENE --out OUT`, asks = ["which_branch"]) keeps its threshold and each path
in OUT/store/which-branch-path/ as they finish; `report.md` has the table only once every path is done. This
prints the same measures for the paths kept so far (one markdown row each, the docs/fem3d.md tables): the limit
load and its fraction of the 3D threshold, the largest distance of a typed path to its type up to the limit, the
snap barriers at the common loads of the paths kept (`branches3d.barriers`; they move when a path with a lower
limit is added), the pattern at the end (and the odd degrees' share of its departure from the sphere, which tells
one dimple from two antipodal ones, where the path recorded it) and the lowest eigenvalues there.
"""
import argparse
import json
import sys
from pathlib import Path

from reproduction.errors import InputError
from reproduction.files import write_csv
from reproduction.physics import harmonics
from reproduction.pipeline.report import markdown_table
from reproduction.studies import which_branch as branches3d


def kept_pieces(store: Path) -> tuple[dict, dict]:
    """(threshold, {path name: path}) of the study whose pieces `store` keeps (a store folder, or a folder of its
    which-branch-path files); typed paths first, then seeds."""
    threshold, paths = None, {}
    folder = store / "which-branch-path" if (store / "which-branch-path").is_dir() else store
    for file in sorted(folder.glob("*.json")):
        entry = json.loads(file.read_text())
        name = entry["parts"]["run"]
        if name == "threshold":
            threshold = entry["value"]
        else:
            paths[name] = entry["value"]
    if threshold is None:
        raise SystemExit(f"{store}: no threshold kept (kind which-branch-path)")
    m = threshold["first"]["m"]
    order = list(harmonics.type_invariants(m))
    key = (lambda n: (0, order.index(n)) if n in order else (1, int(n.split()[-1])))
    return threshold, dict(sorted(paths.items(), key=lambda item: key(item[0])))


def rows_of(threshold: dict, paths: dict) -> list[dict]:
    P_c = threshold["first"]["P"]
    levels = branches3d.common_loads(paths, branches3d.START_FRACTION * P_c)
    out = []
    for name, path in paths.items():
        rows, limit = path["rows"], path["limit"]
        try:
            barrier = branches3d.barriers(rows, levels) if levels else []
        except InputError:  # its saddle lies past these loads (a path that turns above them)
            barrier = ["none at this load"] * len(levels)
        typed = not name.startswith("seed")
        label = name if typed else (f"random, {name} (nearest {path['imperfection']['type']}, "
                                    f"{path['imperfection']['distance']:.2g})")
        lowest = path["stability_end"]["lowest"]
        out.append({
            "imperfection": label,
            "limit P̄ (P̄/P̄_c)": f"{limit['P']:.6f} ({limit['P'] / P_c:.4f})",
            "A there": f"{limit['A']:.4f}",
            "largest distance to its type up to the limit":
                f"{max(r['distances'][name] for r in rows[: limit['index'] + 1]):.2g}"
                if typed else "—",
            **{f"barrier at P̄ = {level:.6f}": (f"{b:.4g}" if isinstance(b, float) else b)
               for level, b in zip(levels, barrier)},
            "pattern at the end (distance)": f"{path['type']} ({path['type_distance']:.2g})",
            # kept by the paths computed since the rows carry each degree (2026-12-24): one dimple or two
            "odd degrees at the end": (f"{branches3d.odd_share(rows[-1]):.2f}" if "rms_by_degree" in rows[-1]
                                       else "not recorded"),
            "A, P̄ at the end": f"{path['A']:.3f}, {rows[-1]['P']:.5f}",
            "unstable at the end: lowest eigenvalues":
                f"{path['stability_end']['n_unstable']}: " + ", ".join(f"{v:.3f}" for v, _ in lowest[:4]),
            "points": len(rows), "status": path["status"]})
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path)
    parser.add_argument("--csv", type=Path)
    args = parser.parse_args(argv)
    threshold, paths = kept_pieces(args.store)
    first = threshold["first"]
    print(f"{threshold['dofs']} DOFs, mesh {threshold['mesh']}: m = {first['m']}, {first['multiplicity']} "
          f"eigenvalues, P̄_c = {first['P']:.6f}, split {100 * first['split']:.2g}%; {len(paths)} paths kept\n")
    rows = rows_of(threshold, paths)
    if not rows:
        return
    print(markdown_table(rows))
    if args.csv:
        write_csv(args.csv, rows, {"mesh": threshold["mesh"], "dofs": threshold["dofs"], **first})


if __name__ == "__main__":
    main(sys.argv[1:])
