"""Every import in the backend points down its layers, and the daemon uses only the backend's
domain and its wire shapes: a module never reaches up into what builds on it (``mrpos --help`` on a robot computer
then imports no web stack, no database and no speech models)."""

from __future__ import annotations

import ast
from pathlib import Path

from tests.support.corpus import SRC

BACKEND = SRC / "backend"
# low to high; a module imports from its own layer's package or any lower layer, never a higher
# one, and never a sibling of the same rank (inference and the store know nothing of each other)
LAYERS = [
    {"__init__", "domain", "data", "lifetime"},  # lifetime: the OS binding children to parents, no imports
    {"wire"},  # the shapes the daemon reads and writes: pydantic over the domain
    {"settings"},
    {"inference"},
    {"store"},
    {"services"},
    {"reports"},  # adapters the services are handed through a port (domain/report.ReportWriter)
    {"api", "tls"},
    {"launch"},
    {"demo"},
    {"cli"},
]
SIBLINGS_APART = [{"inference", "store"}]


def rank(top: str) -> int:
    return next(i for i, names in enumerate(LAYERS) if top in names)


def resolved(node: ast.ImportFrom, package: list[str]) -> list[str]:
    """What ``from ..x import y`` in a module of ``package`` names, as the parts of an absolute
    name (["store", "x"]); an absolute import's own module."""
    if not node.level:
        return (node.module or "").split(".")
    base = package[: len(package) - (node.level - 1)]
    return base + (node.module.split(".") if node.module else [])


def imports(path: Path, root: Path) -> list[tuple[str, int]]:
    """The backend top-level packages a module imports (relative imports resolved), with line numbers."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    package = parts[:-1]  # a module's package; an __init__'s is its own folder
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            target = resolved(node, package)
            # "from . import launch" in a top-level module names modules; "from ... import __version__", the root's own
            known = {n for layer in LAYERS for n in layer}
            names = [target[0]] if target else [a.name if a.name in known else "__init__" for a in node.names]
            found += [(n, node.lineno) for n in names]
        elif isinstance(node, ast.ImportFrom | ast.Import):
            modules = [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
            for m in modules:
                if m and m.startswith("mrpos.backend."):
                    found.append((m.split(".")[2], node.lineno))
    return found


def upward(root: Path) -> list[str]:
    bad = []
    for path in sorted(root.rglob("*.py")):
        here = path.relative_to(root).parts[0].removesuffix(".py")
        for there, line in imports(path, root):
            if there == here:
                continue
            apart = any({here, there} <= pair for pair in SIBLINGS_APART)
            if rank(there) > rank(here) or apart:
                bad.append(f"{path.relative_to(root)}:{line} ({here}) imports {there}")
    return bad


def test_every_backend_import_points_down_its_layers():
    assert upward(BACKEND) == []


def test_the_daemon_uses_only_the_backends_domain_and_wire_shapes():
    used = set()
    for path in (SRC / "daemon").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("mrpos.backend"):
                if node.module == "mrpos.backend":  # "from mrpos.backend import wire"
                    used |= {a.name for a in node.names}
                else:
                    used.add(node.module.split(".")[2])
            elif isinstance(node, ast.Import):
                used |= {a.name.split(".")[2] for a in node.names if a.name.startswith("mrpos.backend.")}
    assert used == {"domain", "wire"}, used


def test_the_check_sees_an_upward_import(tmp_path):
    """The check itself: a store module importing services is caught, relative or absolute."""
    (tmp_path / "store").mkdir()
    (tmp_path / "store" / "rows.py").write_text("from ..services.robots import RobotMap\n")
    (tmp_path / "domain").mkdir()
    (tmp_path / "domain" / "x.py").write_text("import mrpos.backend.api.app\n")
    assert sorted(b.split(" ", 1)[1] for b in upward(tmp_path)) == ["(domain) imports api", "(store) imports services"]


def module_graph(root: Path, package: str) -> dict[str, set[str]]:
    """Each module of ``root`` (dotted, under ``package``) and the modules of ``root`` it imports at
    its top level, those for type checking (``if TYPE_CHECKING:``) too; not imports inside functions."""
    names = {
        ".".join((package, *p.relative_to(root).with_suffix("").parts)).removesuffix(".__init__"): p
        for p in root.rglob("*.py")
    }
    graph: dict[str, set[str]] = {}
    for name, path in names.items():
        is_package = path.name == "__init__.py"
        here = name.split(".") if is_package else name.split(".")[:-1]
        found: set[str] = set()
        body = ast.parse(path.read_text(), str(path)).body
        checking = [n.body for n in body if isinstance(n, ast.If) and "TYPE_CHECKING" in ast.unparse(n.test)]
        for node in body + [n for block in checking for n in block]:
            if isinstance(node, ast.ImportFrom):
                target = ".".join(resolved(node, here))
                for a in node.names:  # a submodule named is what is loaded; a name, its module
                    module = f"{target}.{a.name}" if f"{target}.{a.name}" in names else target
                    if module in names:
                        found.add(module)
            elif isinstance(node, ast.Import):
                found |= {a.name for a in node.names if a.name in names}
        graph[name] = found - {name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One import cycle through each module that is on one (depth-first, in name order)."""
    found, done = [], set()

    def walk(node: str, path: list[str]) -> None:
        if node in path:
            found.append(path[path.index(node) :] + [node])
            return
        if node in done:
            return
        for nxt in sorted(graph[node]):
            walk(nxt, path + [node])
        done.add(node)

    for start in sorted(graph):
        walk(start, [])
    return found


def test_no_module_imports_itself_round_a_circle():
    """A circle (command -> models -> extract -> command, once; types only, one way) makes import
    order matter and no module on it can be read, or tested, alone."""
    for folder, package in ((BACKEND, "mrpos.backend"), (SRC / "daemon", "mrpos.daemon")):
        graph = module_graph(folder, package)
        assert cycles(graph) == [], cycles(graph)[:3]


def test_the_cycle_check_sees_a_circle(tmp_path):
    (tmp_path / "a.py").write_text("from . import b\n")
    (tmp_path / "b.py").write_text("from .a import thing\n")
    (tmp_path / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .d import D\n")
    (tmp_path / "d.py").write_text("def f():\n    from . import c\n")  # at call time: no circle
    assert cycles(module_graph(tmp_path, "pkg")) == [["pkg.a", "pkg.b", "pkg.a"]]
    (tmp_path / "d.py").write_text("from . import c\n")
    assert ["pkg.c", "pkg.d", "pkg.c"] in cycles(module_graph(tmp_path, "pkg"))  # a type-only circle too


def test_routes_get_their_services_as_typed_dependencies():
    """``request.app.state`` is a service locator: untyped, and unseen by a reader of a route's
    signature. The composition root (api/app.py) puts one typed Services there and api/deps.py
    alone reads it, handing each part out as an Annotated dependency."""
    readers = [
        str(p.relative_to(BACKEND))
        for p in BACKEND.rglob("*.py")
        if "app.state" in p.read_text() and p.relative_to(BACKEND).as_posix() not in ("api/app.py", "api/deps.py")
    ]
    assert readers == []
