"""The claims' own computations (`reproduction.paper.claims.compute`): what the published numbers read beyond the
figures' scenes (the low-voltage snap windows, fresh searches at the claims' walls, the viscoelastic limits, a grid
of limit points), kept in the figures' store so that `make archive` only reads it back.  No picture:
figures/out/claims.csv lists each claim, its status and its value.  `make figures` runs it last (the claims also
read the other figures' results); the finite-element claims on the mesh of `--mesh` or REPRODUCTION_MESH.
"""

import sys

from figures.output import STORE, mesh_name, write_table
from reproduction.paper import claims
from reproduction.progress import Progress

NAME = "claims"
COLUMNS = ("key", "figure", "status", "expected", "reproduced_value", "computed")


def main(argv=None):
    mesh = mesh_name(argv)
    with Progress(len(claims.CLAIMS), "claims") as bar:
        rows = claims.compute(STORE, mesh, progress=bar.step, quiet=False)
    write_table(NAME, [{k: r[k] for k in COLUMNS} for r in rows],
                {"mesh": mesh, "claims": len(rows), "scenes": len(claims.extra_scenes(mesh)),
                 "as_expected": sum(r["status"] == r["expected"] for r in rows)})


if __name__ == "__main__":
    main(sys.argv[1:])
