"""Lint and types are part of the test run: ruff (pycodestyle, pyflakes, import order, bugbear,
pyupgrade, and the formatter's layout) and mypy (strict in every package)."""

from __future__ import annotations

import subprocess
import sys
import tomllib

from tests.support.corpus import REPO

# every .py of the repository
PYTHON = ["src", "tests", "bench", "ros", "ops", "docs", "clients/unity/Tools~"]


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


def test_each_package_lives_in_the_folder_of_its_name():
    """A src layout: every package setuptools installs is the folder its dotted name says under
    src/ (no mapping onto other folders, no links for mypy), so that tools reading the imports see
    the same names the code runs under."""
    setuptools = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert setuptools["package-dir"] == {"": "src"}
    for package in setuptools["packages"]:
        assert (REPO / "src" / package.replace(".", "/")).is_dir(), package  # data folders have no __init__
    on_disk = {".".join(p.parent.relative_to(REPO / "src").parts) for p in (REPO / "src").rglob("__init__.py")}
    assert on_disk <= set(setuptools["packages"]), on_disk - set(setuptools["packages"])  # none left out
    assert not (REPO / ".typecheck").exists()
