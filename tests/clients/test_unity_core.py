"""The HoloLens client's pure-C# core: compiled with Mono's mcs, its NUnit tests run with
nunit-console, the contract tests against a real `mrpos serve` on loopback."""

import os
import subprocess
import uuid
import xml.etree.ElementTree as ET

import httpx

from mrpos.backend.demo import seed_room
from mrpos.backend.domain.events import Actor
from mrpos.backend.services import paper_study, studies
from mrpos.backend.store import queries
from mrpos.backend.store.event_store import EventStore
from mrpos.backend.store.engine import make_engine
from mrpos.backend.store.tokens import TokenRepository
from tests.support.corpus import REPO, SPEECH, SRC
from tests.support.server import bearer, start_server

UNITY = REPO / "clients" / "unity"


def running_trial(db_path, token_name: str, manual_token: str) -> None:
    """The paper's study with participant P01's first trial running on ``token_name``, which may end it,
    and P02's manual trial on ``manual_token``, with the voice calibration sent to that device."""
    store = EventStore(db_path)
    with store.write(Actor("experimenter", "admin")) as tx:
        stages = paper_study.stages(queries.list_labels(tx.conn))
        study = studies.create(tx, str(uuid.uuid4()), "contract", ["mrpos", "manual"], stages)
        for code in ("P01", "P02"):
            studies.register(tx, study.id, code)
            studies.record_consent(tx, study.id, code, study.consent[0].version)
        studies.start_trial(tx, study.id, "P01", "mrpos", "Stage 1", token_name, participant_ends=True)
        studies.start_trial(tx, study.id, "P02", "manual", "Stage 1", manual_token)
        studies.send_prompt(tx, study.id, manual_token, "P02", studies.Step.CALIBRATION, None, None)
    store.dispose()


def test_core_compiles_and_its_nunit_tests_pass_against_a_real_server(db_path, tmp_path):
    seed_room(db_path, SRC / "backend" / "data" / "demo-room.json")
    tokens = TokenRepository(make_engine(db_path))
    token, daemon = tokens.create("hololens-csharp", "headset"), tokens.create("robot-daemon", "daemon")
    manual = tokens.create("hololens-manual", "headset")
    running_trial(db_path, "hololens-csharp", "hololens-manual")  # what the study's contract tests read
    # pings every 0.5 s: the contract test of the stream's watchdog hears them instead of waiting 15 s
    server = start_server(db_path, extra_env={"MRPOS_ROBOT_STALE_S": "3600", "MRPOS_SSE_PING_S": "0.5"})
    try:
        # a localised robot, as a headset's Go (naming no robot) needs one: the server sends nobody otherwise
        pose = {"position": {"x": 0, "y": 0, "z": 0}, "rotation": {"x": 0, "y": 0, "z": 0, "w": 1}}
        reported = httpx.post(f"{server.url}/v1/robots/robot-1/pose", json=pose, headers=bearer(daemon))
        assert reported.status_code == 204
        env = {**os.environ, "MRPOS_CONTRACT_URL": server.url, "MRPOS_CONTRACT_TOKEN": token, "MRPOS_SPEECH_DIR": str(SPEECH),
               "MRPOS_CONTRACT_MANUAL_TOKEN": manual,
               "MRPOS_UNITY_BUILD": str(tmp_path / "build")}
        done = subprocess.run(["bash", str(UNITY / "run-tests.sh")], env=env, capture_output=True, text=True, timeout=600)
    finally:
        server.process.terminate()
        server.process.wait(10)
    assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-3000:]
    assert not (UNITY / "build").exists()  # nothing is built inside the package: Unity would import it
    results = ET.parse(tmp_path / "build" / "TestResult.xml").getroot()
    assert int(results.get("total")) >= 30
    assert (results.get("failures"), results.get("errors"), results.get("ignored"), results.get("not-run")) == ("0", "0", "0", "0")
    ran = {c.get("name").split(".")[-1] for c in results.iter("test-case") if c.get("executed") == "True"}
    assert {
        "LabelAddInteractionUndoAndGo",
        "GoModeInteractionAndProblems",
        "FollowsTheEventStream",
        "TheStageButtonReadsItsTrialAndEndsIt",
        "AManualTrialRefusesSpeechAndRecordsTheAirTappedBeacon",
        "TheVoiceCalibrationIsHeardAndFinished",
    } <= ran  # the contract tests really ran


def test_without_a_server_the_script_says_the_contract_tests_did_not_run(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith("MRPOS_CONTRACT")}
    env.update({"MRPOS_SPEECH_DIR": str(SPEECH), "MRPOS_UNITY_BUILD": str(tmp_path / "build")})
    done = subprocess.run(["bash", str(UNITY / "run-tests.sh")], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "NOT running the contract tests" in done.stderr
    results = ET.parse(tmp_path / "build" / "TestResult.xml").getroot()
    assert results.get("failures") == "0" and results.get("errors") == "0"
