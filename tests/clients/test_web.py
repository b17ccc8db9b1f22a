"""The browser client (clients/web): its Vitest unit tests, its production bundle, and the whole
interaction end to end in Debian's Chromium against a real ``mrpos demo`` (models loaded, the
paper's room seeded, the simulated robot and the daemon), desktop and WebXR (IWER)."""

from __future__ import annotations

import gzip
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from tests.support import speechgen
from tests.support.corpus import REPO, SPEECH
from tests.support.server import free_port

WEB = REPO / "clients" / "web"
BUDGET_GZ = 400 * 1024


def run(cmd: list[str], env: dict | None = None, timeout: int = 900) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=WEB, env=env, capture_output=True, text=True, timeout=timeout)


def passed(output: str) -> int:
    plain = re.sub(r"\x1b\[[0-9;]*m", "", output)
    m = re.search(r"Tests\s+(\d+) passed", plain)
    return int(m.group(1)) if m else 0


def test_unit_tests_of_the_pure_modules_pass():
    r = run(["npx", "vitest", "run", "--config", "vitest.config.ts"])
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-4000:]
    assert passed(out) >= 20 and " failed" not in re.sub(r"\x1b\[[0-9;]*m", "", out), out[-2000:]


def test_the_typescript_passes_eslint_strict_and_prettier():
    """As ruff checks and formats the Python: typescript-eslint's strict rules (no `any`, no `!`
    in the page's code; no empty catch without a comment saying why) and Prettier's format."""
    linted = run(["npx", "--no-install", "eslint", "."])
    assert linted.returncode == 0, (linted.stdout + linted.stderr)[-4000:]
    formatted = run(["npx", "--no-install", "prettier", "--check", "."])
    assert formatted.returncode == 0, (formatted.stdout + formatted.stderr)[-4000:]


def test_the_pages_api_types_are_generated_from_the_current_contract(tmp_path):
    """clients/web/src/contract.ts is openapi-typescript's reading of the server's OpenAPI document:
    a schema changed without regenerating it (ops/web-contract.sh) fails here, not in a browser."""
    doc = tmp_path / "openapi.json"
    made = subprocess.run([sys.executable, "-m", "mrpos.backend.cli", "openapi", "--out", str(doc)], cwd=REPO)
    assert made.returncode == 0
    fresh = tmp_path / "contract.ts"
    r = run(["npx", "--no-install", "openapi-typescript", str(doc), "-o", str(fresh)])
    assert r.returncode == 0, (r.stdout + r.stderr)[-2000:]
    checked_in = (WEB / "src" / "contract.ts").read_text()
    assert fresh.read_text() == checked_in, "clients/web/src/contract.ts is out of date: run ops/web-contract.sh"


def test_the_production_page_is_small_offline_and_carries_no_emulator():
    r = run(["npm", "run", "--silent", "build"])
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]
    dist = WEB / "dist"
    assets = [p for p in (dist / "assets").iterdir() if p.suffix in (".js", ".css")]
    total = sum(len(gzip.compress(p.read_bytes(), 9)) for p in assets)
    assert total < BUDGET_GZ, f"{total / 1024:.0f} kB gzipped"
    text = "".join(p.read_text(errors="ignore") for p in assets) + (dist / "index.html").read_text()
    assert "SyntheticEnvironmentModule" not in text and "metaQuest3" not in text  # IWER is for test builds
    assert ".mrpos=" not in text.replace(" ", "")  # so are the hooks tests read (window.mrpos)
    assert not re.search(r"""(src|href)=["']https?://""", text)  # nothing from a CDN
    assert (dist / "capture-worklet.js").is_file() and (dist / "marker.svg").is_file()


def test_mrpos_serves_the_page_beside_the_api(client):
    page = client.get("/")
    assert page.status_code == 200 and "text/html" in page.headers["content-type"]
    if (WEB / "dist" / "index.html").is_file():
        assert '<canvas id="scene"' in page.text
        study = client.get("/study/")  # the experimenter's page, beside the headset's
        assert study.status_code == 200 and 'id="people-table"' in study.text
    else:
        assert "not built" in page.text
    assert client.get("/docs").status_code == 200 and client.get("/v1/labels").status_code == 200


def test_the_page_end_to_end_in_chromium(tmp_path, ros_env):
    build = run(["npm", "run", "--silent", "build:test"])
    assert build.returncode == 0, (build.stdout + build.stderr)[-3000:]
    db, port = tmp_path / "web.db", free_port()
    env = {**ros_env, "MRPOS_WEB_DIR": str(WEB / "dist-test")}
    log = open(tmp_path / "demo.log", "w+")
    demo = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mrpos.backend.cli",
            "--db",
            str(db),
            "demo",
            "--port",
            str(port),
            "--log-level",
            "warning",
        ],
        cwd=REPO,
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        deadline = time.monotonic() + 120
        token = None
        while token is None:
            assert demo.poll() is None and time.monotonic() < deadline, open(tmp_path / "demo.log").read()
            found = re.search(r"#token=(\S+)", open(tmp_path / "demo.log").read())
            token = found.group(1) if found else None
            time.sleep(0.2)
        url = f"http://127.0.0.1:{port}"
        admin = re.search(r"admin\s+token (\S+)", open(tmp_path / "demo.log").read())
        assert admin, open(tmp_path / "demo.log").read()
        import httpx

        while True:  # the models load before the server answers
            try:
                if httpx.get(f"{url}/healthz", timeout=2).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            assert time.monotonic() < deadline, open(tmp_path / "demo.log").read()
            time.sleep(0.3)
        time.sleep(2.0)  # the daemon subscribes and the sim robot's action server comes up
        out = tmp_path / "screens"
        talk = tmp_path / "talk.wav"  # talk that names a place of the room, for the page to ignore
        talk.write_bytes(speechgen.spoken("the television is broken again"))
        go = tmp_path / "go.wav"  # a crisp "go": 0.20 s of voice to the page's VAD (bench/vad_cutoff.py)
        go.write_bytes(_after_silence(speechgen.spoken("go", "en-us", 240)))
        pause = tmp_path / "pause.wav"  # one command with a 1.2 s pause inside, for Space held through it (< 8 s)
        said = [speechgen.spoken("make one here", "en-us"), speechgen.spoken("facing the television", "en-us")]
        pause.write_bytes(_after_silence(*said, lead_s=1.0))
        # a request heard as talk ("Place, be confessing the tissue box"): held Talk makes it act
        misheard = tmp_path / "misheard.wav"
        misheard.write_bytes(_after_silence(speechgen.spoken("place be confessing the tissue box please", "flite:slt", 150)))
        e2e = run(
            ["npx", "vitest", "run", "--config", "vitest.e2e.config.ts"],
            timeout=1500,
            env={
                **os.environ,
                "MRPOS_URL": url,
                "MRPOS_TOKEN": token,
                "MRPOS_ADMIN_TOKEN": admin.group(1),  # the experimenter's, for the Stage button's trial
                "MRPOS_SPEECH": str(SPEECH),
                "MRPOS_OUT": str(out),
                "MRPOS_TALK_WAV": str(talk),
                "MRPOS_GO_WAV": str(go),
                "MRPOS_PAUSE_WAV": str(pause),
                "MRPOS_MISHEARD_WAV": str(misheard),
            },
        )
        report = e2e.stdout + e2e.stderr
        assert e2e.returncode == 0, report[-8000:]
        assert passed(report) >= 10, report[-3000:]
        shots = (
            "after-add.png",
            "after-go.png",
            "xr-after-add.png",
            "talk-ignored.png",
            "talk-ignored-phone.png",
            "misheard-held.png",
            "scene-desktop.png",
            "scene-phone.png",
            "scene-top-view.png",
            "inspector.png",
            "phone-menu-open.png",
            "docs.png",
            "stage.png",
            "manual-placed.png",
            "experimenter-running.png",
            "experimenter-manual.png",
            "xr-manual-moved.png",
            "experimenter.png",
            "experimenter-sus.png",
            "participant-demographics.png",
            "participant-calibration.png",
            "participant-sus.png",
        )
        for shot in shots:
            assert (out / shot).stat().st_size > 10_000, shot
    finally:
        demo.send_signal(signal.SIGINT)
        try:
            demo.wait(30)
        except subprocess.TimeoutExpired:
            demo.kill()


def _after_silence(*parts: bytes, lead_s: float = 2.5, gap_s: float = 1.2) -> bytes:
    """WAVs joined with ``gap_s`` of silence between them, after ``lead_s``: the page opens, the
    test aims, and only then does the voice start."""
    import io
    import wave

    frames = []
    for p in parts:
        with wave.open(io.BytesIO(p)) as w:
            frames.append(w.readframes(w.getnframes()))
    silence = lambda s: b"\0\0" * int(16000 * s)  # noqa: E731
    out = io.BytesIO()
    with wave.open(out, "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(16000)
        w.writeframes(silence(lead_s) + silence(gap_s).join(frames) + silence(1.0))
    return out.getvalue()


@pytest.fixture(autouse=True)
def _node_modules():
    if not (WEB / "node_modules").is_dir():
        pytest.fail("clients/web/node_modules is missing: run bash ops/setup.sh (it runs npm ci)")
