"""The code a published figure was measured on: the source files its producer runs, found by
following the imports from the producer's entry modules through the checkout, each with a
digest of what it does.

A file's digest is of its syntax tree without docstrings (``ast.dump``), so a comment, a
docstring or a reflowed line changes nothing, and any change of what the code does changes
it. Other files a measurement reads (the viewer's page, a sweep file) are digested as bytes.
The same functions read the working tree or a commit (through one ``git cat-file --batch``),
so the code of a record made before records kept their code can be digested at its commit.

The records machinery itself (how blocks are hashed, produced and rendered) is left out: a
change to it stales no figure (:data:`MACHINERY`).
"""

import ast
import fnmatch
import functools
import hashlib
import subprocess
from pathlib import Path

from evohw.params.paths import SOURCE_CHECKOUT

__all__ = ["LAYERS", "MACHINERY", "module_path", "imported", "closure", "digest",
           "code_digests", "changed_files", "GitReader", "TreeReader"]

#: Where each part of the import name lived in the checkout before its code moved into evohw/
#: (2026-12-25): the closures of records read at older commits.
LAYERS = {"params": "params", "hdl": "hdl", "sim": "sim", "host": "host"}
#: The records machinery: hashing, producing and rendering the published figures (globs; with
#: where they lived before, for the closures read at older commits).
MACHINERY = ("evohw/host/lab/results/*", "evohw/host/commands/results.py",
             "host/lab/results/*", "host/commands/results.py", "host/records/results.py",
             "host/records/code.py")


def _is_machinery(path):
    return any(fnmatch.fnmatch(path, pattern) for pattern in MACHINERY)


def module_path(name, exists):
    """The checkout path of module ``name`` (``evohw.host.cli`` -> ``evohw/host/cli.py``, a
    package -> its ``__init__.py``; in a tree of before the move, ``host/cli.py``), or None for
    a module outside evohw or not in the tree (``exists(path)`` says which paths are)."""
    parts = name.split(".")
    if parts[0] != "evohw":
        return None
    if len(parts) == 1:
        return "evohw/__init__.py"
    for folder in dict.fromkeys((f"evohw/{parts[1]}", LAYERS.get(parts[1], f"evohw/{parts[1]}"))):
        base = "/".join([folder, *parts[2:]])
        for path in (f"{base}.py", f"{base}/__init__.py"):
            if exists(path):
                return path
    return None


@functools.lru_cache(maxsize=4096)
def _tree(text):
    """A source's syntax tree (None when it does not parse), once per text: the closures of
    many records share most files."""
    try:
        return ast.parse(text)
    except SyntaxError:
        return None


@functools.lru_cache(maxsize=8192)
def imported(text, when_imported=False):
    """The evohw modules a source imports anywhere in it (inside functions too), as names
    (evohw imports absolutely only); with ``when_imported``, only those its import runs (the
    module's own statements, not its functions'). ``from evohw.a import b`` gives ``evohw.a``
    and ``evohw.a.b`` (the latter a module or not: :func:`module_path` tells)."""
    tree = _tree(text)
    if tree is None:
        return frozenset()
    found = set()
    for node in (_statements(tree.body) if when_imported else ast.walk(tree)):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
    return frozenset(m for m in found if m == "evohw" or m.startswith("evohw."))


def _statements(body):
    """A module's statements, into its ``if`` and ``try`` blocks but not its functions."""
    for node in body:
        yield node
        for block in ("body", "orelse", "finalbody", "handlers"):
            inner = getattr(node, block, None)
            if isinstance(node, (ast.If, ast.Try, ast.ExceptHandler)) and inner:
                yield from _statements(inner)


def closure(entries, reader):
    """``{path: text}`` of every file the modules ``entries`` import, directly or not, with
    the packages they live in, through ``reader`` (:class:`TreeReader` or
    :class:`GitReader`), less the records machinery."""
    # (a module's packages run when it is imported, but of their code only their own
    # statements: a package's functions import what they use when they are called)
    files, todo = {}, [(name, False) for name in entries]
    seen = set()
    while todo:
        name, as_package = todo.pop()
        if (name, as_package) in seen or (name, False) in seen:
            continue
        seen.add((name, as_package))
        parts = name.split(".")
        todo += [(".".join(parts[:k]), True) for k in range(1, len(parts))]
        path = module_path(name, reader.exists)
        if path is None or _is_machinery(path):
            continue
        files[path] = text = files.get(path) or reader.read(path)
        todo += [(m, False) for m in imported(text, when_imported=as_package)]
    return files


@functools.lru_cache(maxsize=4096)
def digest(path, text):
    """A file's digest: of its syntax tree without docstrings for Python (so comments,
    docstrings and formatting do not count), of its bytes for any other file."""
    if path.endswith(".py") and _tree(text) is not None:
        tree = ast.parse(text)                  # (a copy of its own: the docstrings go)
        for node in ast.walk(tree):
            body = getattr(node, "body", None)
            if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                    and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                body[0] = ast.Pass()
        text = ast.dump(tree)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def code_digests(entries, patterns=(), reader=None):
    """``{path: digest}`` of the code a measurement runs: the import closure of ``entries``
    and the files matching ``patterns`` (globs relative to the checkout), read by ``reader``
    (default: the working tree)."""
    reader = reader or TreeReader()
    files = closure(entries, reader)
    for path in reader.paths():
        if path not in files and any(fnmatch.fnmatch(path, p) for p in patterns):
            files[path] = reader.read(path)
    return {path: digest(path, text) for path, text in sorted(files.items())}


def changed_files(recorded, now):
    """The paths whose digest differs between two :func:`code_digests`, added and removed
    ones included, sorted."""
    return sorted(p for p in set(recorded) | set(now) if recorded.get(p) != now.get(p))


class TreeReader:
    """The checkout's working tree (its files as they are; :meth:`paths` lists those git
    tracks)."""

    def __init__(self, root=None):
        self.root = Path(root or SOURCE_CHECKOUT)
        self._texts = {}                       # (a reader is used while the tree holds still)

    def exists(self, path):
        return (self.root / path).is_file()

    def read(self, path):
        if path not in self._texts:
            self._texts[path] = (self.root / path).read_text()
        return self._texts[path]

    @functools.cached_property
    def _tracked(self):
        listing = subprocess.run(["git", "-C", str(self.root), "ls-files"], capture_output=True,
                                 text=True, timeout=60)
        if listing.returncode != 0:
            raise OSError(f"git ls-files failed in {self.root}: {listing.stderr.strip()}")
        return [p for p in listing.stdout.splitlines() if self.exists(p)]

    def paths(self):
        return self._tracked


class GitReader:
    """The tree of a commit of the checkout, read through one ``git cat-file --batch``
    process (a context manager). Raises OSError when the commit is not in the repository."""

    def __init__(self, commit, root=None):
        self.root = Path(root or SOURCE_CHECKOUT)
        listing = subprocess.run(["git", "-C", str(self.root), "ls-tree", "-r", "--name-only",
                                  commit], capture_output=True, text=True, timeout=60)
        if listing.returncode != 0:
            raise OSError(f"commit {commit[:12]} is not in this repository "
                          f"({listing.stderr.strip()})")
        self.commit, self._paths = commit, set(listing.stdout.splitlines())
        self._cat = subprocess.Popen(["git", "-C", str(self.root), "cat-file", "--batch"],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._cat.stdin.close()
        self._cat.wait(timeout=60)

    def exists(self, path):
        return path in self._paths

    def paths(self):
        return sorted(self._paths)

    def read(self, path):
        self._cat.stdin.write(f"{self.commit}:{path}\n".encode())
        self._cat.stdin.flush()
        header = self._cat.stdout.readline().split()
        if len(header) != 3:
            raise OSError(f"{path} is not in commit {self.commit[:12]}")
        data = self._cat.stdout.read(int(header[2]))
        self._cat.stdout.read(1)                         # the newline after the object
        return data.decode()
