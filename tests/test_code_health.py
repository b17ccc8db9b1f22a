"""Lint and types are part of the test run: ruff (pycodestyle, pyflakes, import order, bugbear,
pyupgrade, and the formatter's layout) and mypy (strict on the domain and the use cases)."""

from __future__ import annotations

import subprocess
import sys
import tomllib

from tests.support.corpus import REPO

# every .py of the repository
PYTHON = ["backend", "daemon", "migrations", "tests", "bench", "ros", "ops", "docs", "clients/unity/Tools~"]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=REPO, capture_output=True, text=True, timeout=600)


def test_every_python_file_of_the_repository_is_linted():
    tracked = subprocess.run(["git", "ls-files", "*.py"], cwd=REPO, capture_output=True, text=True).stdout.split()
    assert tracked and all(any(f.startswith(d + "/") for d in PYTHON) for f in tracked), tracked


def test_ruff_finds_nothing():
    lint = run("ruff", "check", "--output-format", "concise", *PYTHON)
    assert lint.returncode == 0, lint.stdout[-4000:] + lint.stderr[-2000:]
    layout = run("ruff", "format", "--check", *PYTHON)
    assert layout.returncode == 0, layout.stdout[-4000:] + layout.stderr[-2000:]


def test_mypy_finds_nothing():
    typed = run("mypy")  # the packages pyproject names, under the names they run as
    assert typed.returncode == 0, typed.stdout[-6000:] + typed.stderr[-2000:]


def test_mypy_sees_each_package_where_setuptools_puts_it():
    """.typecheck/mrpos/ mirrors pyproject's package-dir, so that mypy knows mrpos.backend.* as
    the code runs (the daemon's use of the backend's payloads is typed, not Any)."""
    mapped = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-dir"]
    links = REPO / ".typecheck"
    for package, folder in mapped.items():
        link = links.joinpath(*package.split("."))
        assert link.is_symlink() and link.resolve() == (REPO / folder).resolve(), package
    assert sorted(p.name for p in (links / "mrpos").iterdir()) == sorted(p.split(".")[1] for p in mapped)
