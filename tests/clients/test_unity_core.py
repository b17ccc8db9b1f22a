"""The HoloLens client's pure-C# core: compiled with Mono's mcs, its NUnit tests run with
nunit-console, the contract tests against a real `mrpos serve` on loopback."""

import os
import subprocess
import xml.etree.ElementTree as ET

from backend.cli import seed_room
from backend.store.engine import make_engine
from backend.store.tokens import TokenRepository
from tests.conftest import REPO, SPEECH, start_server

UNITY = REPO / "clients" / "unity"


def test_core_compiles_and_its_nunit_tests_pass_against_a_real_server(db_path):
    seed_room(db_path, REPO / "ops" / "demo-room.json")
    token = TokenRepository(make_engine(db_path)).create("hololens-csharp", "headset")
    server = start_server(db_path)
    try:
        env = {**os.environ, "MRPOS_CONTRACT_URL": server.url, "MRPOS_CONTRACT_TOKEN": token, "MRPOS_SPEECH_DIR": str(SPEECH)}
        done = subprocess.run(["bash", str(UNITY / "run-tests.sh")], env=env, capture_output=True, text=True, timeout=600)
    finally:
        server.process.terminate()
        server.process.wait(10)
    assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-3000:]
    results = ET.parse(UNITY / "build" / "TestResult.xml").getroot()
    assert int(results.get("total")) >= 20
    assert (results.get("failures"), results.get("errors"), results.get("ignored"), results.get("not-run")) == ("0", "0", "0", "0")
    ran = {c.get("name").split(".")[-1] for c in results.iter("test-case") if c.get("executed") == "True"}
    assert {"LabelAddInteractionUndoAndGo", "GoModeInteractionAndProblems", "FollowsTheEventStream"} <= ran  # the contract tests really ran
