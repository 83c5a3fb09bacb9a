"""The house's structure: everything is importable under the one name ``evohw``, dependencies
point one way (host -> sim -> hdl -> params), there are no import circles, the compiled models
load without Amaranth, and nothing cites a path outside the repository."""

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

ROOT = Path(__file__).resolve().parent.parent
#: The four layers: subpackages of evohw (evohw/params/ ...), each also a top-level link of the
#: repository (params -> evohw/params ...), the card's folders.
LAYERS = {"params": "evohw.params", "hdl": "evohw.hdl", "sim": "evohw.sim",
          "host": "evohw.host"}
#: Where the code is (the links are not walked: a file is found once, by its own path).
PACKAGES = ("evohw",)
#: A layer may import only layers of a lower or equal rank (evohw's own API is the top).
RANK = {"params": 0, "hdl": 1, "sim": 2, "host": 3, "evohw": 4}
#: The models: sim subpackages that must not import the gateware (or Amaranth).
MODELS = ("evohw.sim.beam", "evohw.sim.vfpga", "evohw.sim.ga", "evohw.sim.lut",
          "evohw.sim.engine", "evohw.sim.pendulum")


def _module_name(path):
    """The import name of a file of the repository (``evohw/host/cli.py``, or ``host/cli.py``
    through the layer's link -> ``evohw.host.cli``)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    if parts[0] in LAYERS:
        parts.insert(0, "evohw")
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
    """The layer a module belongs to (``evohw.sim.beam.fast`` -> ``sim``; evohw's own modules
    -> ``evohw``; anything else -> its top-level name)."""
    parts = name.split(".")
    if parts[0] == "evohw":
        return parts[1] if len(parts) > 1 and parts[1] in LAYERS else "evohw"
    return parts[0]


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


def _folder(name):
    """The folder a module lives in, as a package name (``evohw.host.lab.sweeps.runners`` ->
    ``evohw.host.lab.sweeps``; ``evohw.hdl.designs`` -> ``evohw.hdl``)."""
    parts = name.split(".")
    if parts[0] != "evohw" or len(parts) < 3:
        return ".".join(parts[:2])
    depth = 2
    while depth < len(parts) and (ROOT.joinpath(*parts[:depth + 1])).is_dir():
        depth += 1
    return ".".join(parts[:depth])


def _folder_graph(graph):
    """The imports between folders: an edge a -> b when a module of folder a imports one of b."""
    folders = {}
    for a, deps in graph.items():
        for b in deps:
            if _folder(a) != _folder(b):
                folders.setdefault(_folder(a), set()).add(_folder(b))
    return folders


#: The lab: what uses the run library to study, compare and publish (sweeps, peers, studies,
#: benchmarks, the software GA and its experiments, the published results). The library never
#: imports it; the command line and the Python API, the front doors, stand above both.
LAB = ("evohw.host.lab",)
FRONT_DOORS = ("evohw.host.commands", "evohw.host.cli")


def _lab_imports(graph):
    return sorted(f"{a} -> {b}" for a, deps in graph.items() for b in deps
                  if not a.startswith(LAB + FRONT_DOORS) and b.startswith(LAB)
                  and _top(a) != "evohw")


def test_there_are_no_import_circles_between_folders():
    graph, _ = _graph()
    circles = _circles(_folder_graph(graph))
    assert not circles, f"import circles between folders: {circles}"


def test_the_lab_is_above_the_library():
    graph, _ = _graph()
    assert (ROOT / "evohw" / "host" / "lab").is_dir(), "host/lab/ holds the lab"
    wrong = _lab_imports(graph)
    assert not wrong, "the run library imports the lab:\n" + "\n".join(wrong)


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
    graph = {"evohw.hdl.a": {"evohw.sim.b"}, "evohw.sim.b": {"evohw.hdl.a", "evohw.params.c"},
             "evohw.params.c": set()}
    assert _upward(graph) == ["evohw.hdl.a -> evohw.sim.b"]
    assert _circles(graph) == [["evohw.hdl.a", "evohw.sim.b"]]
    assert _imports("evohw.host.x", ROOT / "host" / "cli.py") >= {"argparse", "importlib", "sys"}
    folders = {"evohw.host.lab.sweeps.a": {"evohw.host.records.b"},
               "evohw.host.records.b": {"evohw.host.lab.sweeps.c"}, "evohw.host.lab.sweeps.c": set()}
    assert _circles(_folder_graph(folders)) == [["evohw.host.lab.sweeps", "evohw.host.records"]]
    assert _lab_imports({"evohw.host.records.b": {"evohw.host.lab.sweeps.a"},
                         "evohw.host.lab.sweeps.a": {"evohw.host.records.b"}}) == [
        "evohw.host.records.b -> evohw.host.lab.sweeps.a"]


def test_the_compiled_models_load_without_amaranth():
    code = ("import sys\n"
            "import evohw.sim.beam.fast, evohw.sim.vfpga.fast, evohw.sim.engine.compiled\n"
            "import evohw.sim.lut.beam, evohw.sim.lut.pendulum, evohw.sim.ga.unit\n"
            "import evohw.sim.beam.model, evohw.params.systems\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'amaranth'\n"
            "             or m.startswith('evohw.hdl'))\n"
            "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip()
    assert out == "", f"the models imported: {out}"


def test_every_command_module_is_listed_and_loads_its_arguments():
    from evohw.host.cli import COMMANDS, build_parser
    listed = {module for module, _ in COMMANDS.values()}
    # (besides the commands: their shared options and the docs' reference made from them)
    present = {_module_name(p) for p in (ROOT / "evohw" / "host" / "commands").glob("*.py")
               if p.stem not in ("__init__", "options", "reference")}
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


def test_one_import_name_and_the_wheel_holds_every_package():
    """The wheel is evohw/ and everything in it (every folder of Python files a package the
    setuptools search finds), and no module of the house imports a layer by its bare folder
    name (``import sim``)."""
    from setuptools import find_packages
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "package-dir" not in config and config["packages"]["find"] == {"include": ["evohw*"]}
    folders = {_module_name(p.parent / "__init__.py") for p in (ROOT / "evohw").rglob("*.py")}
    assert set(find_packages(str(ROOT), include=["evohw*"])) == folders
    bare = sorted(f"{name} imports {i}" for name, path in _modules().items()
                  for i in _imports(name, path) if i.split(".")[0] in LAYERS)
    assert not bare, "imports by a bare top-level name:\n" + "\n".join(bare)
    tests = sorted(f"{p.relative_to(ROOT)} imports {i}" for p in (ROOT / "tests").rglob("*.py")
                   for i in _imports("tests.x", p) if i.split(".")[0] in LAYERS)
    assert not tests, "tests import a bare top-level name:\n" + "\n".join(tests)


def test_test_only_tools_are_not_runtime_dependencies():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    runtime = {d.split(">")[0].split("[")[0].split("=")[0].strip()
               for d in project["dependencies"]}
    assert not runtime & {"pytest", "pytest-xdist", "cocotbext-uart"}
    assert {"pytest", "pytest-xdist"} <= {d.split(">")[0] for d in
                                          project["optional-dependencies"]["test"]}


def test_static_tools_resolve_every_evohw_import():
    """An IDE's static analysis (jedi, as editors use it) resolves the evohw.* imports of the
    code to the files they are, without running the package's import machinery: the code is in
    evohw/, and the card's top-level folders link to it (hdl -> evohw/hdl, ...)."""
    import jedi
    project = jedi.Project(ROOT, sys_path=[str(ROOT)], added_sys_path=[], smart_sys_path=False)
    modules = _modules()
    probes = sorted({m for m in modules if m.startswith("evohw.")
                     and _top(m) in LAYERS})[::7]              # a spread of every layer's modules
    source = "".join(f"import {m}\n" for m in probes)
    script = jedi.Script(source, path=str(ROOT / "probe.py"), project=project)
    unresolved = []
    for line, name in enumerate(probes, 1):
        found = script.goto(line, len(f"import {name}"), follow_imports=True)
        paths = {d.module_path.resolve() for d in found if d.module_path}
        if modules[name].resolve() not in paths:
            unresolved.append(f"{name}: {sorted(map(str, paths)) or 'not found'}")
    assert len(probes) > 20 and not unresolved, "\n".join(unresolved)
    for layer in LAYERS:
        link = ROOT / layer
        assert link.is_symlink() and link.resolve() == (ROOT / "evohw" / layer).resolve(), link
