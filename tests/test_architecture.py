"""The architecture, read from the imports: who may import what.

* `reproduction/` never imports `figures/` or matplotlib (physics and solvers do no plotting);
* everything outside `fem/` and `studies/` (physics, continuation, boundaries, scene, store, pipeline, paper, cli)
  loads no finite-element stack (dolfinx, ufl, basix, PETSc, SLEPc, gmsh, mpi4py) when imported, and evaluating an
  analytical claim or answering an analytical scene does not load it either;
* the finite-element detection (`detect` and `eigen` of fem/axisymmetric and fem/shell) never reaches the impedance solver, so that it finds
  bifurcations independently;
* only fem/compat.py names what differs between dolfinx 0.5 and 0.9.

The checks read the source with `ast`; a fixture shows once that a forbidden import added to a package is caught.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("dolfinx", "ufl", "basix", "ffcx", "petsc4py", "slepc4py", "gmsh", "mpi4py")
#: Everything but the finite elements and the studies made of them loads no FE stack.
FE_PARTS = ("fem/", "studies/")
DETECTION = ("fem/axisymmetric/detect.py", "fem/axisymmetric/eigen.py", "fem/shell/detect.py", "fem/shell/eigen.py")
IMPEDANCE = ("reproduction.physics.impedance", "reproduction.physics.stability", "reproduction.physics.thresholds", "reproduction.physics.stroh",
             "reproduction.physics.shooting", "reproduction.pipeline")
# Names that differ between dolfinx 0.5 and 0.9 (docs/debian13.md): element constructors, function spaces, a
# Function's PETSc vector, JIT keywords, the lifting keyword, dofmap layouts.
VERSION_SPECIFIC = {"VectorElement", "FiniteElement", "MixedElement", "FunctionSpace", "functionspace", "petsc_vec",
                    "jit_params", "jit_options", "form_compiler_params", "form_compiler_options", "mixed_element",
                    "basix_cell", "ufl_cell", "vector", "list", "dofmap"}


def imports(path: Path, top_level_only: bool) -> set[str]:
    """Modules imported by a source file (relative imports resolved against the `reproduction` package);
    `top_level_only`: those run when the module is imported (not inside functions)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found |= {f"{node.module}.{a.name}" for a in node.names}
    return found


def module_file(package_root: Path, module: str) -> Path | None:
    """The file of `reproduction.x.y` under package_root (the folder holding `reproduction/`), if it exists."""
    parts = module.split(".")
    for candidate in (package_root.joinpath(*parts).with_suffix(".py"), package_root.joinpath(*parts, "__init__.py")):
        if candidate.exists():
            return candidate
    return None


def closure(package_root: Path, start: Path, package: str = "reproduction") -> set[str]:
    """Every module loaded when `start` is imported: its top-level imports, followed through the package."""
    seen, todo, out = set(), [start], set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        for module in imports(path, top_level_only=True):
            out.add(module)
            if module.split(".")[0] == package:
                target = module_file(package_root, module)
                if target is not None:
                    todo.append(target)
                    init = target.parent / "__init__.py"
                    if init.exists():
                        todo.append(init)
    return out


def violations(package_root: Path) -> list[str]:
    """Every breach of the contract in the `reproduction` package under package_root."""
    pkg = package_root / "reproduction"
    out = []
    for path in sorted(pkg.rglob("*.py")):
        name = path.relative_to(pkg).as_posix()
        for module in imports(path, top_level_only=False):
            if module.split(".")[0] in ("figures", "matplotlib"):
                out.append(f"{name} imports {module}: reproduction/ does no plotting")
        if not name.startswith(FE_PARTS):
            heavy = sorted(m for m in closure(package_root, path) if m.split(".")[0] in HEAVY)
            if heavy:
                out.append(f"{name} loads {heavy[0]} when imported: the analytical path needs no finite elements")
        if name in DETECTION:
            reached = imports(path, top_level_only=False) | closure(package_root, path)
            bad = sorted(m for m in reached if m.startswith(IMPEDANCE))
            if bad:
                out.append(f"{name} reaches {bad[0]}: the FE detection must not use the impedance solver")
        if name != "fem/compat.py" and name.startswith("fem/"):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                attr = node.attr if isinstance(node, ast.Attribute) else None
                keyword = node.arg if isinstance(node, ast.keyword) else None
                used = attr or keyword
                if used in VERSION_SPECIFIC and _dolfinx_sense(node, used):
                    out.append(f"{name}:{node.lineno} uses {used}: a name that differs between dolfinx 0.5 and 0.9 "
                               "(put it in fem/compat.py)")
    return out


def _dolfinx_sense(node, name: str) -> bool:
    """Whether an attribute is the dolfinx one: `dofmap.list`, `X.dofmap` of a function space or geometry,
    `u.vector`, `ufl.FiniteElement` ...; plain words such as a list's `.list` elsewhere do not count."""
    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id == "compat":
        return False  # a call into the compatibility layer
    if name == "list":
        return isinstance(node.value, ast.Attribute) and node.value.attr == "dofmap"
    if name == "dofmap":
        return isinstance(node.value, ast.Attribute) and node.value.attr == "geometry"
    if name == "vector":
        return isinstance(node.value, ast.Name) and node.value.id in ("u", "w", "uh", "function")
    return True


def test_the_project_keeps_the_contract():
    assert violations(ROOT) == []


def test_a_forbidden_import_is_caught(tmp_path):
    """Copy the package, add one forbidden import of each kind, and see each reported."""
    import shutil

    shutil.copytree(ROOT / "reproduction", tmp_path / "reproduction", ignore=shutil.ignore_patterns("__pycache__"))
    assert violations(tmp_path) == []
    radial = tmp_path / "reproduction" / "physics" / "radial.py"
    radial.write_text(radial.read_text() + "\nimport dolfinx\n")
    eigen = tmp_path / "reproduction" / "fem" / "axisymmetric" / "eigen.py"
    eigen.write_text(eigen.read_text() + "\n\ndef _leak():\n    from reproduction.physics import impedance\n")
    stability = tmp_path / "reproduction" / "physics" / "stability.py"
    stability.write_text(stability.read_text() + "\n\ndef _plot():\n    import matplotlib.pyplot\n")
    found = violations(tmp_path)
    assert any(v.startswith("physics/radial.py loads dolfinx") for v in found)
    assert any(v.startswith("physics/stability.py loads dolfinx") for v in found)  # through its import of radial
    assert any(v.startswith("fem/axisymmetric/eigen.py reaches reproduction.physics.impedance") for v in found)
    assert any(v.startswith("physics/stability.py imports matplotlib") for v in found)


@pytest.mark.parametrize("code", [
    "from reproduction.paper.claims import CLAIMS, Context; next(c for c in CLAIMS if c.key == 'fig3-snap-order')"
    ".evaluate(Context())",
    "from reproduction import paper, pipeline; pipeline.run(paper.elastic_monolayer(0.9), quiet=True)",
])
def test_analytical_work_loads_no_finite_elements(code):
    check = (f"import sys; {code}; heavy = [m for m in {HEAVY!r} if m in sys.modules]; "
             "assert not heavy, heavy")
    done = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
