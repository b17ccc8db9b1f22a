"""SpeechTurns: one command heard at a time, tokens taken in turn, a cap per token and in all."""

import asyncio
import io
import threading
import time
import wave

import httpx
import numpy as np
import pytest

from mrpos.backend.api.problems import Problem
from mrpos.backend.api.turns import SpeechTurns
from tests.support.corpus import SPEECH
from tests.support.server import bearer, start_server, stop_server


def test_a_token_that_waits_is_served_before_another_tokens_burst_goes_on():
    async def scenario() -> list[str]:
        turns, order = SpeechTurns(per_token=10, total=20), []
        gate = threading.Event()

        def work(name: str):
            def run() -> None:
                if name == "a1":
                    gate.wait(5)  # holds the models while the others queue up
                order.append(name)

            return run

        burst = [asyncio.create_task(turns.run("a", work(f"a{i}"))) for i in range(1, 5)]
        await asyncio.sleep(0.05)
        late = asyncio.create_task(turns.run("b", work("b1")))
        await asyncio.sleep(0.05)
        gate.set()
        await asyncio.gather(*burst, late)
        return order

    order = asyncio.run(scenario())
    assert order[0] == "a1" and order[1] == "b1", order  # b never had a turn: it goes next
    assert order[2:] == ["a2", "a3", "a4"]


def test_two_tokens_alternate_and_only_one_command_is_heard_at_a_time():
    async def scenario() -> tuple[list[str], int]:
        turns, order, busy, most = SpeechTurns(per_token=10, total=20), [], [0], [0]

        def work(name: str):
            def run() -> None:
                busy[0] += 1
                most[0] = max(most[0], busy[0])
                order.append(name)
                busy[0] -= 1

            return run

        tasks = [asyncio.create_task(turns.run(w, work(f"{w}{i}"))) for i in range(3) for w in ("a", "b")]
        await asyncio.gather(*tasks)
        return order, most[0]

    order, most = asyncio.run(scenario())
    assert most == 1
    assert [name[0] for name in order] == ["a", "b"] * 3


def test_admission_caps_per_token_and_in_all_and_gives_places_back():
    turns = SpeechTurns(per_token=2, total=3)
    a1, a2 = turns.admit("a"), turns.admit("a")
    with pytest.raises(Problem) as refused:
        turns.admit("a")
    assert refused.value.status == 429 and refused.value.headers == {"Retry-After": "1"}
    b1 = turns.admit("b")
    with pytest.raises(Problem) as full:
        turns.admit("c")
    assert full.value.status == 503
    a1()
    a1()  # giving back twice gives back once
    turns.admit("c")
    with pytest.raises(Problem):
        turns.admit("a")  # a still holds one, c one, b one: the server is full
    a2(), b1()
    turns.admit("a")


def test_a_cancelled_waiter_passes_its_turn_on():
    async def scenario() -> list[str]:
        turns, order = SpeechTurns(), []
        gate = threading.Event()
        first = asyncio.create_task(turns.run("a", lambda: (gate.wait(5), order.append("a"))))
        await asyncio.sleep(0.05)
        gone = asyncio.create_task(turns.run("b", lambda: order.append("b")))
        last = asyncio.create_task(turns.run("c", lambda: order.append("c")))
        await asyncio.sleep(0.05)
        gone.cancel()
        gate.set()
        await first
        await last
        return order

    assert asyncio.run(scenario()) == ["a", "c"]


def _ten_seconds_of_speech() -> bytes:
    """Commands from the shared set end to end, 10 s of 16 kHz mono: what a long upload holds."""
    rate, pcm = 16_000, []
    for path in sorted(SPEECH.glob("u*.wav")):
        with wave.open(str(path)) as w:
            assert w.getframerate() == rate and w.getnchannels() == 1
            pcm.append(np.frombuffer(w.readframes(w.getnframes()), np.int16))
        if sum(map(len, pcm)) >= 10 * rate:
            break
    out = io.BytesIO()
    with wave.open(out, "wb") as w:
        w.setnchannels(1), w.setsampwidth(2), w.setframerate(rate)
        w.writeframes(np.concatenate(pcm)[: 10 * rate].tobytes())
    return out.getvalue()


def test_a_burst_of_long_uploads_from_one_headset_waits_its_turn_and_holds_nobody_up(db_path, tokens):
    """45 concurrent 10 s uploads from one headset once held routes that share the worker pool for
    5.4 s; now four are taken, the rest refused at once, and another headset's command goes next."""
    srv = start_server(db_path)
    clip = _ten_seconds_of_speech()
    answers: dict[str, list[tuple[int, float]]] = {"a": [], "b": []}
    polls: list[float] = []
    done = threading.Event()

    def upload(who: str, token: str) -> None:
        r = httpx.post(
            f"{srv.url}/v1/stt", files={"audio": ("c.wav", clip, "audio/wav")}, headers=bearer(token), timeout=120
        )
        assert r.status_code in (200, 429), r.text
        if r.status_code == 429:
            assert r.headers["content-type"] == "application/problem+json" and r.headers["retry-after"] == "1"
        answers[who].append((r.status_code, time.perf_counter()))

    def poll() -> None:
        with httpx.Client(base_url=srv.url, headers=bearer(tokens.viewer)) as c:
            while not done.is_set():
                started = time.perf_counter()
                assert c.get("/v1/beacons").status_code == 200
                polls.append(time.perf_counter() - started)
                time.sleep(0.05)

    try:
        poller = threading.Thread(target=poll)
        poller.start()
        burst = [threading.Thread(target=upload, args=("a", tokens.headset)) for _ in range(12)]
        for t in burst:
            t.start()
        time.sleep(0.3)
        other = threading.Thread(target=upload, args=("b", tokens.other_headset))
        other.start()
        for t in [*burst, other]:
            t.join(180)
        done.set()
        poller.join()
    finally:
        stop_server(srv)
    heard = sorted(at for status, at in answers["a"] if status == 200)
    assert len(heard) == 4 and sum(status == 429 for status, _ in answers["a"]) == 8, answers["a"]
    [(status, b_at)] = answers["b"]
    assert status == 200 and b_at < heard[-1], "the other headset waited behind the whole burst"
    assert max(polls) < 0.5, f"a room poll took {max(polls):.2f} s beside the uploads"
