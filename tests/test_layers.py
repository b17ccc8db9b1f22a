"""Every import in the backend points down its layers, and the daemon uses only the backend's
domain and its wire shapes: a module never reaches up into what builds on it (``mrpos --help`` on a robot computer
then imports no web stack, no database and no speech models)."""

from __future__ import annotations

import ast
from pathlib import Path

from tests.support.corpus import REPO

BACKEND = REPO / "backend"
# low to high; a module imports from its own layer's package or any lower layer, never a higher
# one, and never a sibling of the same rank (inference and the store know nothing of each other)
LAYERS = [
    {"__init__", "domain", "data"},
    {"wire"},  # the shapes the daemon reads and writes: pydantic over the domain
    {"settings"},
    {"inference"},
    {"store"},
    {"services"},
    {"api", "tls"},
    {"launch"},
    {"demo"},
    {"cli"},
]
SIBLINGS_APART = [{"inference", "store"}]


def rank(top: str) -> int:
    return next(i for i, names in enumerate(LAYERS) if top in names)


def imports(path: Path, root: Path) -> list[tuple[str, int]]:
    """The backend top-level packages a module imports (relative imports resolved), with line numbers."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    package = parts[:-1]  # a module's package; an __init__'s is its own folder
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = package[: len(package) - (node.level - 1)]
            target = base + (node.module.split(".") if node.module else [])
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
    for path in (REPO / "daemon").rglob("*.py"):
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
