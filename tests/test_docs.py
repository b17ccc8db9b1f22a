"""The README and the documentation site: the site builds with every link and page in place, the
README stays short and points at files that exist, and the generated parts are generated."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys

from tests.support.corpus import REPO

BENCH_MARK = "<!-- written by bench/voice_pipeline.py --markdown: rerun it, do not edit by hand -->"


def test_the_site_builds_strictly_and_loads_nothing_from_elsewhere(tmp_path):
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    built = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    pages = list(site.rglob("*.html"))
    assert len(pages) >= 20
    # what a page loads (scripts, images, frames, stylesheets, fonts), not what it links to
    loads = re.compile(r'<(?:script|img|iframe)\b[^>]*\bsrc="(?:https?:)?//|<link\b[^>]*\bhref="(?:https?:)?//', re.I)
    assert not [p.name for p in pages if loads.search(p.read_text())]
    api = (site / "api.html").read_text()
    assert "urn:mrpos:problem:too-many-commands" in api and "POST /v1/interactions" in api
    assert (site / "openapi.json").stat().st_size > 10_000


def test_the_readme_is_short_starts_with_the_two_commands_and_its_links_resolve():
    text = (REPO / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    blocks = re.findall(r"```sh\n(.*?)\n```", text, re.S)
    assert blocks[:2] == [
        "bash ops/setup.sh && .venv/bin/mrpos demo",
        "bash ops/setup.sh && .venv/bin/python -m pytest",
    ]
    links = [t for t in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text) if "://" not in t]
    assert links and all((REPO / t).exists() for t in links), [t for t in links if not (REPO / t).exists()]


def test_the_speech_results_are_the_benchmarks_own_output():
    table = (REPO / "docs" / "generated" / "voice-pipeline.md").read_text()
    assert table.splitlines()[0] == BENCH_MARK
    assert re.search(r"^Run \d{4}-\d{2}-\d{2} on .+: `bench/voice_pipeline\.py", table, re.M)
    assert "| add/edit: exact ordered labels |" in table and "Table V beside ours" in table


def test_every_problem_type_raised_with_a_literal_slug_is_found_for_the_api_page():
    sys.path.insert(0, str(REPO / "docs" / "hooks"))
    try:
        import generated
    finally:
        sys.path.pop(0)
    planted = ast.parse(
        'raise Problem(409, "planted-conflict", "x")\n'
        'problem_response(status=1, slug="not literal")\n'
        'TABLE = [(errors.Gone, 410, "planted-gone")]\n'
        "self._refuse(431, 'too big')\n"
    )
    assert generated._literal_problems(planted) == {
        (409, "planted-conflict"),
        (410, "planted-gone"),
        (431, "request-header-fields-too-large"),
    }
