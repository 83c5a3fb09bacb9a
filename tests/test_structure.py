"""The house's structure: dependencies point one way (host -> sim -> hdl -> params), there are
no import circles, the compiled models load without Amaranth, and nothing cites a path outside
the repository."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("params", "hdl", "sim", "host", "evohw")
#: A package may import only packages of a lower or equal rank.
RANK = {"params": 0, "hdl": 1, "sim": 2, "host": 3, "evohw": 4}
#: The models: sim subpackages that must not import the gateware (or Amaranth).
MODELS = ("sim.beam", "sim.vfpga", "sim.ga", "sim.lut", "sim.engine", "sim.pendulum")


def _module_name(path):
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules():
    return {_module_name(p): p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")}


def _imports(name, path):
    """Every module this module imports, anywhere in it (function bodies too)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(parent + ([node.module] if node.module else []))
            found.add(base)
            found.update(f"{base}.{alias.name}" for alias in node.names)
    return found


def _graph():
    modules = _modules()
    return {name: {i for i in _imports(name, path) if i in modules and i != name}
            for name, path in modules.items()}, modules


def _top(name):
    return name.split(".")[0]


def _upward(graph):
    return sorted(f"{a} -> {b}" for a, deps in graph.items() for b in deps
                  if RANK[_top(b)] > RANK[_top(a)])


def _circles(graph):
    """The import circles: Tarjan's strongly connected components of more than one module."""
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return circles


def test_no_module_imports_upward():
    graph, _ = _graph()
    upward = _upward(graph)
    assert not upward, "imports against the layering (host -> sim -> hdl -> params):\n" \
        + "\n".join(upward)


def test_models_import_no_gateware_and_nothing_imports_the_tests():
    modules = _modules()
    bad = []
    for name, path in modules.items():
        imports = _imports(name, path)
        if name.startswith(MODELS) and any(_top(i) in ("hdl", "amaranth") for i in imports):
            bad.append(f"{name} (a model) imports the gateware or Amaranth")
        if any(_top(i) == "tests" for i in imports):
            bad.append(f"{name} imports a test module")
    assert not bad, "\n".join(bad)


def test_there_are_no_import_circles():
    graph, _ = _graph()
    assert not _circles(graph), f"import circles: {_circles(graph)}"


def test_the_checks_find_an_upward_import_and_a_circle():
    graph = {"hdl.a": {"sim.b"}, "sim.b": {"hdl.a", "params.c"}, "params.c": set()}
    assert _upward(graph) == ["hdl.a -> sim.b"]
    assert _circles(graph) == [["hdl.a", "sim.b"]]
    assert _imports("host.x", ROOT / "host" / "cli.py") >= {"argparse", "importlib", "sys"}


def test_the_compiled_models_load_without_amaranth():
    code = ("import sys\n"
            "import sim.beam.fast, sim.vfpga.fast, sim.engine.evolution, sim.lut.beam\n"
            "import sim.lut.pendulum, sim.ga.unit, sim.beam.model, params.systems\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('amaranth', 'hdl'))\n"
            "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip()
    assert out == "", f"the models imported: {out}"


def test_every_command_module_is_listed_and_loads_its_arguments():
    from host.cli import COMMANDS, build_parser
    listed = {module for module, _ in COMMANDS.values()}
    present = {_module_name(p) for p in (ROOT / "host" / "commands").glob("*.py")
               if p.stem not in ("__init__", "options")}
    assert listed == present
    build_parser()                     # every command's arguments can be built


@pytest.mark.parametrize("pattern", ["shared/SPEC", "../shared", "SPEC section", "SPEC §"])
def test_nothing_cites_a_path_outside_the_repository(pattern):
    files = [p for pkg in (*PACKAGES, "tests", "docs") for p in (ROOT / pkg).rglob("*")
             if p.suffix in (".py", ".md") and p != Path(__file__).resolve()]
    files.append(ROOT / "README.md")
    hits = [f"{p.relative_to(ROOT)}:{n}" for p in files
            for n, line in enumerate(p.read_text().splitlines(), 1) if pattern in line]
    assert not hits, f"{pattern!r} cited in: {', '.join(hits)}"
