"""MkDocs hook: the API page's reference, made from the code at build time, never typed by hand.

- ``openapi.json``: the document ``mrpos openapi`` writes (what ``/openapi.json`` serves), added to
  the site so that it can be downloaded and read offline;
- ``<!-- operations -->`` in api.md: every operation of that document, by path, with its summary
  and the statuses it answers;
- ``<!-- problem-types -->``: every problem type the backend can answer with, found in its source
  (each ``Problem(status, "slug", ...)`` and the like), with the files that raise it.
"""

from __future__ import annotations

import ast
import json
import tempfile
from http import HTTPStatus
from pathlib import Path
from types import SimpleNamespace

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
METHODS = ("get", "post", "put", "patch", "delete")
# calls whose first two arguments are a status and a problem's slug
PROBLEM_CALLS = {"Problem", "problem_response", "problem_body"}
# calls (the connection guard's) that take a status alone: the slug is the status's phrase
PHRASE_CALLS = {"_raw_problem", "_refuse"}


def _openapi() -> dict:
    from mrpos.backend.cli import cmd_openapi

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "openapi.json"
        cmd_openapi(SimpleNamespace(out=out))
        return json.loads(out.read_text())


def operations(doc: dict) -> str:
    rows = ["| operation | what | answers |", "| --- | --- | --- |"]
    for path, ops in sorted(doc["paths"].items()):
        for method in METHODS:
            if method not in ops:
                continue
            op = ops[method]
            what = (op.get("summary") or op.get("description", "").split("\n")[0]).replace("|", "\\|")
            statuses = ", ".join(sorted(op.get("responses", {})))
            rows.append(f"| `{method.upper()} {path}` | {what} | {statuses} |")
    return "\n".join(rows)


def _literal_problems(tree: ast.AST) -> set[tuple[int, str]]:
    found: set[tuple[int, str]] = set()
    for node in ast.walk(tree):
        args: list[ast.expr] = []
        if isinstance(node, ast.Call):
            name = node.func.id if isinstance(node.func, ast.Name) else getattr(node.func, "attr", "")
            if name in PROBLEM_CALLS:
                args = list(node.args[:2])
            elif name in PHRASE_CALLS and node.args:
                status = node.args[0]
                if isinstance(status, ast.Constant) and isinstance(status.value, int):
                    found.add((status.value, HTTPStatus(status.value).phrase.lower().replace(" ", "-")))
        elif isinstance(node, ast.Tuple) and len(node.elts) == 3:  # (DomainError, status, slug) tables
            args = list(node.elts[1:])
        if len(args) == 2 and all(isinstance(a, ast.Constant) for a in args):
            status, slug = (a.value for a in args)  # type: ignore[attr-defined]
            if isinstance(status, int) and isinstance(slug, str) and 400 <= status < 600:
                found.add((status, slug))
    return found


def problem_types() -> str:
    where: dict[tuple[int, str], set[str]] = {}
    for path in sorted((ROOT / "src" / "mrpos" / "backend").rglob("*.py")):
        for key in _literal_problems(ast.parse(path.read_text())):
            where.setdefault(key, set()).add(str(path.relative_to(ROOT)))
    rows = ["| status | `type` | raised in |", "| --- | --- | --- |"]
    for (status, slug), files in sorted(where.items()):
        rows.append(
            f"| {status} {HTTPStatus(status).phrase} | `urn:mrpos:problem:{slug}` | {', '.join(sorted(files))} |"
        )
    return "\n".join(rows)


_doc: dict = {}


def on_files(files, config):
    _doc.update(_openapi())
    text = json.dumps(_doc, indent=1, sort_keys=True) + "\n"
    files.append(File.generated(config, "openapi.json", content=text))
    return files


def on_page_markdown(markdown: str, page, config, files) -> str:
    if page.file.src_uri != "api.md":
        return markdown
    return markdown.replace("<!-- operations -->", operations(_doc)).replace("<!-- problem-types -->", problem_types())
