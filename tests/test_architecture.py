"""The architecture, read from the imports: who may import what.

* `reproduction/` never imports `figures/` or matplotlib (physics and solvers do no plotting);
* everything outside `fem/` and `studies/` (physics, continuation, boundaries, scene, store, pipeline, paper, cli)
  loads no finite-element stack (dolfinx, ufl, basix, PETSc, SLEPc, gmsh, mpi4py) when imported, and evaluating an
  analytical claim or answering an analytical scene does not load it either;
* the finite-element detection (`detect` and `eigen` of fem/axisymmetric and fem/shell) never reaches the impedance
  solver, so that it finds bifurcations independently;
* only fem/compat.py names what differs between dolfinx 0.5 and 0.9;
* the packages form layers (`LAYERS`): a module imports only its own package and lower layers, so the import
  graph has no cycle, imports inside functions counted;
* the project's own modules are imported at the top of a module, except the finite elements and the studies
  (`LATE`), which the analytical layers load only when a scene asks for them;
* no module is longer than `MAX_LINES`;
* one name, one thing: a public name (a function, class or constant at module level) is defined in one module
  only, except the names of `SHARED_NAMES` (each module's logger; the entry points that the two finite-element
  models, fem/axisymmetric and fem/shell, both provide, and the radial and FE histories).

The checks read the source with `ast`; a fixture shows once that a forbidden import added to a package is caught.
"""

from __future__ import annotations

import ast
import functools
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("dolfinx", "ufl", "basix", "ffcx", "petsc4py", "slepc4py", "gmsh", "mpi4py")
#: Everything but the finite elements and the studies made of them loads no FE stack.
FE_PARTS = ("fem/", "studies/")
DETECTION = ("fem/axisymmetric/detect.py", "fem/axisymmetric/eigen.py", "fem/shell/detect.py", "fem/shell/eigen.py")
IMPEDANCE = ("reproduction.physics.impedance", "reproduction.physics.stability", "reproduction.physics.thresholds",
             "reproduction.physics.stroh", "reproduction.physics.shooting", "reproduction.pipeline")
# Names that differ between dolfinx 0.5 and 0.9 (docs/debian13.md): element constructors, function spaces, a
# Function's PETSc vector, JIT keywords, the lifting keyword, dofmap layouts.
VERSION_SPECIFIC = {"VectorElement", "FiniteElement", "MixedElement", "FunctionSpace", "functionspace", "petsc_vec",
                    "jit_params", "jit_options", "form_compiler_params", "form_compiler_options", "mixed_element",
                    "basix_cell", "ufl_cell", "vector", "list", "dofmap"}


#: The layers, lowest first: a module may import its own package and the layers below it.
LAYERS = (("log", "errors", "interrupt"), ("files", "progress", "version"), ("pool",), ("scene",), ("store",),
          ("physics", "continuation"), ("boundaries", "fem"), ("studies",), ("pipeline",), ("paper",), ("cli",),
          ("__init__", "__main__"))
#: Packages the lower layers may import late (inside a function): the optional finite-element stack.
LATE = ("fem", "studies")
MAX_LINES = 600
#: Public names several modules define on purpose: {name: why}.
SHARED_NAMES = {"LOG": "each module's logger", "detect": "the detection of each FE model (fem/*/detect.py)",
                "model_for": "the model of a scene for each FE model (fem/*/problem.py)",
                "integrate": "the history of each solver (physics/history.py, fem/axisymmetric/viscous_history.py)"}


@functools.lru_cache(maxsize=None)
def syntax_tree(source: str) -> ast.Module:
    """The parsed source, once per text (the checks walk the same files many times; an edited copy is new text)."""
    return ast.parse(source)


def parse(path: Path) -> ast.Module:
    return syntax_tree(path.read_text(encoding="utf-8"))


@functools.lru_cache(maxsize=None)
def _imports_of(source: str, top_level_only: bool) -> frozenset[str]:
    tree = syntax_tree(source)
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found |= {f"{node.module}.{a.name}" for a in node.names}
    return frozenset(found)


def imports(path: Path, top_level_only: bool) -> set[str]:
    """Modules imported by a source file (relative imports resolved against the `reproduction` package);
    `top_level_only`: those run when the module is imported (not inside functions)."""
    return set(_imports_of(path.read_text(encoding="utf-8"), top_level_only))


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
                # not into the root's facade (`reproduction/__init__.py`, the top layer: it loads the pipeline, and
                # every import of the package loads it); the layers keep the modules below from using its names
                facade = package_root / package / "__init__.py"
                if target is not None and target != facade:
                    todo.append(target)
                    init = target.parent / "__init__.py"
                    if init.exists() and init != facade:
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
            tree = parse(path)
            for node in ast.walk(tree):
                attr = node.attr if isinstance(node, ast.Attribute) else None
                keyword = node.arg if isinstance(node, ast.keyword) else None
                used = attr or keyword
                if used in VERSION_SPECIFIC and _dolfinx_sense(node, used):
                    out.append(f"{name}:{node.lineno} uses {used}: a name that differs between dolfinx 0.5 and 0.9 "
                               "(put it in fem/compat.py)")
    return out


def package_of(module: str) -> str:
    """The top package of `reproduction.x.y...` ("x"), or "__init__" for `reproduction` itself."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def layer_of(package: str) -> int | None:
    return next((k for k, layer in enumerate(LAYERS) if package in layer), None)


def project_imports(package_root: Path, path: Path) -> list[tuple[str, int, bool]]:
    """(module, line, inside a function) for every import of a `reproduction` module by a source file, each name
    of a `from reproduction.x import y` resolved to the module `reproduction.x.y` where that is one."""
    tree = parse(path)
    top = {id(node) for node in tree.body}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{a.name}" if module_file(package_root, f"{node.module}.{a.name}") else node.module
                     for a in node.names]
        else:
            continue
        for name in names:
            if name.split(".")[0] == "reproduction":
                found.append((_existing(package_root, name), node.lineno, id(node) not in top))
    return found


def _existing(package_root: Path, module: str) -> str:
    while module.count(".") and module_file(package_root, module) is None:
        module = module.rpartition(".")[0]
    return module


def module_name(package_root: Path, path: Path) -> str:
    parts = list(path.relative_to(package_root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
                on.discard(component[-1])
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def shape_violations(package_root: Path) -> list[str]:
    """Breaches of the layering, the late-import rule, the module size and cycles in the import graph."""
    pkg = package_root / "reproduction"
    out, graph = [], {}
    for path in sorted(pkg.rglob("*.py")):
        name, module = path.relative_to(pkg).as_posix(), module_name(package_root, path)
        own = package_of(module)
        lines = len(path.read_text(encoding="utf-8").splitlines())
        if lines > MAX_LINES:
            out.append(f"{name} has {lines} lines: split it by concern (at most {MAX_LINES})")
        if layer_of(own) is None:
            out.append(f"{name}: package {own!r} is in no layer of LAYERS")
            continue
        for target, line, late in project_imports(package_root, path):
            theirs = package_of(target)
            if target != module:
                graph.setdefault(module, set()).add(target)
            if theirs == own:
                if late:
                    out.append(f"{name}:{line} imports {target} inside a function: import it at the top")
                continue
            if layer_of(theirs) is None or layer_of(theirs) >= layer_of(own):
                if not (late and theirs in LATE and own not in LATE):
                    out.append(f"{name}:{line} imports {target}: {own} may import only lower layers")
            elif late and not (theirs in LATE and own not in LATE):
                out.append(f"{name}:{line} imports {target} inside a function: import it at the top")
    out += [f"import cycle: {' -> '.join(c)}" for c in cycles(graph)]
    return out


def defined_names(package_root: Path) -> dict[str, list[str]]:
    """{public name: the modules that define it at module level} (the facade `__init__.py` of the package, which
    declares the answers' JSON types beside the classes they serialise, is not read)."""
    pkg = package_root / "reproduction"
    out: dict[str, list[str]] = {}
    for path in sorted(pkg.rglob("*.py")):
        if path == pkg / "__init__.py":
            continue
        for node in parse(path).body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                names = [node.name]
            elif isinstance(node, (ast.Assign, ast.AnnAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                names = [x.id for x in targets if isinstance(x, ast.Name)]
            else:
                continue
            for name in names:
                if not name.startswith("_"):
                    out.setdefault(name, []).append(path.relative_to(pkg).as_posix())
    return out


def name_clashes(package_root: Path) -> list[str]:
    """The public names defined in more than one module, outside `SHARED_NAMES`."""
    return [f"{name} is defined in {', '.join(where)}: give each its own name"
            for name, where in defined_names(package_root).items() if len(where) > 1 and name not in SHARED_NAMES]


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


def test_the_project_keeps_its_shape():
    assert shape_violations(ROOT) == []


def test_each_public_name_means_one_thing():
    assert name_clashes(ROOT) == []


def test_a_second_meaning_of_a_name_is_caught(tmp_path):
    import shutil

    shutil.copytree(ROOT / "reproduction", tmp_path / "reproduction", ignore=shutil.ignore_patterns("__pycache__"))
    stroh = tmp_path / "reproduction" / "physics" / "stroh.py"
    stroh.write_text(stroh.read_text() + "\n\ndef pressure(x):\n    return x\n")
    clash = "pressure is defined in physics/radial.py, physics/stroh.py: give each its own name"
    assert name_clashes(tmp_path) == [clash]


def test_a_breach_of_the_shape_is_caught(tmp_path):
    """A late import within the analytical layers, an upward import, a cycle and a long module, each reported."""
    import shutil

    shutil.copytree(ROOT / "reproduction", tmp_path / "reproduction", ignore=shutil.ignore_patterns("__pycache__"))
    assert shape_violations(tmp_path) == []
    radial = tmp_path / "reproduction" / "physics" / "radial.py"
    radial.write_text(radial.read_text() + "\n\ndef _late():\n    from reproduction.physics import stroh\n")
    store = tmp_path / "reproduction" / "store.py"
    store.write_text(store.read_text() + "\nfrom reproduction import pipeline\n")
    stroh = tmp_path / "reproduction" / "physics" / "stroh.py"
    stroh.write_text(stroh.read_text() + "\nfrom reproduction.physics import radial\n" + "\n" * MAX_LINES)
    found = shape_violations(tmp_path)
    assert any(v.startswith("physics/radial.py:") and "inside a function" in v for v in found)
    assert any(v.startswith("store.py:") and "imports reproduction.pipeline" in v for v in found)
    assert any(v.startswith("physics/stroh.py has") for v in found)
    assert any(v.startswith("import cycle:") and "reproduction.physics.stroh" in v for v in found)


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
