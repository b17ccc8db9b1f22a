"""Study use cases: define a study, register participants, run trials on a headset's token, record
what was said in them, score answer sheets, and work out a trial's metrics from the log."""

from __future__ import annotations

import io
import re
import secrets
import tempfile
import uuid
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from ..domain import decisions
from ..domain import payloads as P
from ..domain import questionnaires as Q
from ..domain.errors import Conflict, Forbidden, InvalidInput, NotFound
from ..domain.events import EventType, Role, StreamType
from ..domain.report import Allocation, Report, ReportWriter, SheetRow, TrialRow, report
from ..domain.state import Prompt, StudyState, TrialState
from ..domain.study import (
    AFTER_A_CONDITION,
    Condition,
    Step,
    TrialMetrics,
    allocation,
    calibration_prompts,
    check_stage,
    free_slot,
    instruction_for,
    order_for,
    trial_metrics,
)
from ..store import idempotency, participant_keys, queries, recorder, study_rows, tokens
from ..store.event_store import Tx, utc_now
from . import paper_study, personal
from .common import require_free_id

CODE = re.compile(r"[A-Za-z0-9_-]{1,32}")  # a participant's code: never a name, so no spaces
_BEACON_EVENTS = [t.value for t in EventType if t.value.startswith("Beacon")]


def get(tx: Tx, study_id: str) -> StudyState:
    study = study_rows.get_study(tx.conn, study_id)
    if study is None:
        raise NotFound(f"no study with id {study_id}")
    return study


def get_trial(tx: Tx, trial_id: str) -> TrialState:
    trial = study_rows.get_trial(tx.conn, trial_id)
    if trial is None:
        raise NotFound(f"no trial with id {trial_id}")
    return trial


def create(
    tx: Tx,
    study_id: str,
    name: str,
    conditions: Sequence[str],
    stages: Sequence[P.StudyStage],
    count_ignored: bool = False,
    allocation_seed: int | None = None,
    consent: Sequence[P.ConsentText] = (),
    instructions: Sequence[P.Instruction] = (),
    tlx: str | None = None,
) -> StudyState:
    """``allocation_seed``: the seed of the participants' condition orders (recorded; drawn at
    random when not given). ``consent``: the texts participants agree to, one per version (by
    default the kit's template, which a lab replaces with its ethics board's)."""
    require_free_id(tx, study_id, "study")
    if not name.strip():
        raise InvalidInput("a study needs a name")
    known = {c.value for c in Condition}
    if not conditions or any(c not in known for c in conditions) or len(set(conditions)) != len(conditions):
        raise InvalidInput(f"conditions: one or more of {', '.join(sorted(known))}, each once")
    if not stages:
        raise InvalidInput("a study needs at least one stage")
    if len({s.name for s in stages}) != len(stages):
        raise InvalidInput("each stage needs its own name")
    consent = tuple(consent) or (paper_study.consent_template(),)
    if len({c.version for c in consent}) != len(consent) or any(not c.text.strip() for c in consent):
        raise InvalidInput("each consent text needs its own version and some words")
    instructions = tuple(instructions) or tuple(i for i in paper_study.instructions() if i.condition in conditions)
    for i in instructions:
        if i.condition not in conditions or (i.stage is not None and all(s.name != i.stage for s in stages)):
            where = i.stage or "every stage"
            raise InvalidInput(f"an instruction for {i.condition!r}, {where}: no such condition or stage")
    if tlx not in (None, "raw", "weighted"):
        raise InvalidInput("tlx: 'raw' or 'weighted'")
    live = {label.id for label in queries.list_labels(tx.conn)}
    for stage in stages:
        check_stage(stage)
        for t in stage.targets:
            if t.label_id is not None and t.label_id not in live:
                raise NotFound(f"stage {stage.name!r}: no label with id {t.label_id}")
    event = P.new_event(
        study_id,
        StreamType.STUDY,
        1,
        EventType.STUDY_CREATED,
        P.StudyCreated(
            name.strip(),
            tuple(conditions),
            tuple(stages),
            count_ignored,
            secrets.randbelow(2**31) if allocation_seed is None else allocation_seed,
            consent,
            instructions,
            tlx,
        ),
    )
    [study] = tx.record_as(StudyState, [event])
    return study


def register(tx: Tx, study_id: str, code: str, order: Sequence[str] | None = None) -> P.ParticipantRegistered:
    """A participant by code; ``order``: the conditions in the order they meet them (by default the
    next row of the study's balanced Latin square)."""
    study = get(tx, study_id)
    if not CODE.fullmatch(code):
        raise InvalidInput("a participant's code is 1 to 32 letters, digits, '_' or '-' (a code, never a name)")
    if any(p.code == code for p in study.participants):
        raise Conflict(f"participant {code} is registered in this study already")
    slot = None
    seed = study.allocation_seed
    chosen: tuple[str, ...]
    if order is not None:
        chosen = tuple(order)
    elif seed is None:  # a study from before seeded allocations: the square's rows in turn
        chosen = order_for(study.conditions, len(study.participants))
    else:
        active = [p.slot for p in study.participants if p.slot is not None and p.code not in study.withdrawn]
        slot = free_slot(active)
        chosen = allocation(study.conditions, seed, slot)
    if sorted(chosen) != sorted(study.conditions):
        raise InvalidInput(f"the order lists each of the study's conditions ({', '.join(study.conditions)}) once")
    participant = P.ParticipantRegistered(code, chosen, slot)
    event = P.new_event(study_id, StreamType.STUDY, study.version + 1, EventType.PARTICIPANT_REGISTERED, participant)
    tx.record([event])
    return participant


def _not_withdrawn(study: StudyState, participant: str) -> None:
    if participant in study.withdrawn:
        raise Conflict(f"participant {participant} withdrew from study {study.name!r}: nothing more is recorded")


def _device(tx: Tx, token_name: str, what: str) -> None:
    """``token_name`` is a live headset (or admin) token: what a participant's trials and steps run on."""
    role = tokens.live_role(tx.conn, token_name)
    if role not in (Role.HEADSET, Role.ADMIN):
        raise InvalidInput(f"{what} a live headset token; {token_name!r} is {'not one' if role else 'unknown'}")


def _has_stage(study: StudyState, stage: str) -> None:
    if not any(s.name == stage for s in study.stages):
        raise InvalidInput(f"study {study.name!r} has no stage {stage!r}")


def _registered(study: StudyState, participant: str) -> None:
    if not any(p.code == participant for p in study.participants):
        raise NotFound(f"no participant {participant} in study {study.name!r}; register them first")
    _not_withdrawn(study, participant)


def record_consent(tx: Tx, study_id: str, participant: str, version: str) -> StudyState:
    """The participant agreed to the study's consent text of ``version``; the event's time is when."""
    study = get(tx, study_id)
    _registered(study, participant)
    if not any(c.version == version for c in study.consent):
        known = ", ".join(repr(c.version) for c in study.consent) or "none"
        raise InvalidInput(f"study {study.name!r} has no consent text of version {version!r} (it has {known})")
    agreed = P.ConsentRecorded(participant, version)
    event = P.new_event(study_id, StreamType.STUDY, study.version + 1, EventType.CONSENT_RECORDED, agreed)
    [recorded] = tx.record_as(StudyState, [event])
    return recorded


@dataclass(frozen=True, slots=True)
class Shown:
    """What a participant's device shows for the step sent to it: the study (its TLX scheme, its
    conditions) and step, the trial's instruction, the calibration prompts (each place once)."""

    study: StudyState
    prompt: Prompt
    instruction: str | None
    calibration: list[str]


def send_prompt(
    tx: Tx, study_id: str, token_name: str, participant: str, step: Step, condition: str | None, stage: str | None
) -> Prompt:
    """The experimenter sends a step to the participant's device (their token)."""
    study = get(tx, study_id)
    _registered(study, participant)
    _device(tx, token_name, "a participant's device is")
    if step in AFTER_A_CONDITION or step is Step.INSTRUCTIONS:
        if condition not in study.conditions:
            named = ", ".join(study.conditions)
            raise InvalidInput(f"step {step.value} is for one of the study's conditions ({named})")
    elif condition is not None:
        raise InvalidInput(f"step {step.value} is answered once per participant, for no condition")
    if stage is not None:
        _has_stage(study, stage)
    event = P.new_event(
        study_id,
        StreamType.STUDY,
        study.version + 1,
        EventType.PROMPT_SENT,
        P.PromptSent(token_name, participant, step.value, condition, stage),
    )
    [sent] = tx.record_as(StudyState, [event])
    prompt = sent.prompt_for(token_name)
    assert prompt is not None
    return prompt


def _open_prompt(tx: Tx, token_name: str) -> tuple[StudyState, Prompt] | None:
    """The newest step sent to this device that it has not finished, in any study."""
    found = [(s, p) for s in study_rows.list_studies(tx.conn) if (p := s.prompt_for(token_name)) is not None]
    found = [(s, p) for s, p in found if not p.done and p.step != Step.NONE and p.participant not in s.withdrawn]
    return max(found, key=lambda sp: sp[1].seq, default=None)


def shown(tx: Tx, token_name: str) -> Shown | None:
    """What the caller's device is to show now (None: nothing)."""
    found = _open_prompt(tx, token_name)
    if found is None:
        return None
    study, prompt = found
    instruction = None
    if prompt.step == Step.INSTRUCTIONS and prompt.condition is not None:
        instruction = instruction_for(study.instructions, prompt.condition, prompt.stage)
    places = [label.name for label in queries.list_labels(tx.conn)] if prompt.step == Step.CALIBRATION else []
    return Shown(study, prompt, instruction, calibration_prompts(places))


def prompt_done(tx: Tx, token_name: str, prompt_seq: int) -> tuple[str, Prompt]:
    """The device finished the step sent at ``prompt_seq`` (a stale one, long replaced, is refused);
    the study's id and the step."""
    found = _open_prompt(tx, token_name)
    if found is None or found[1].seq != prompt_seq:
        raise Conflict(f"no open step {prompt_seq} on this device: it was finished or replaced by a newer one")
    study, prompt = found
    event = P.new_event(
        study.id, StreamType.STUDY, study.version + 1, EventType.PROMPT_DONE, P.PromptDone(token_name, prompt.seq)
    )
    tx.record([event])
    return study.id, replace(prompt, done=True)


def _clear_room(tx: Tx) -> tuple[str, ...]:
    """Deletes every standing beacon (events, so that undo and history stay true); their ids."""
    standing = queries.list_beacons(tx.conn)
    tx.record([decisions.delete_beacon(b) for b in standing])
    return tuple(b.id for b in standing)


def start_trial(
    tx: Tx,
    study_id: str,
    participant: str,
    condition: str,
    stage: str,
    token_name: str,
    participant_ends: bool = False,
    practice: bool = False,
    clear_room: bool = True,
) -> TrialState:
    """``practice``: a practice round (never scored); ``clear_room``: the beacons standing are
    deleted first, so the trial starts in a clean room (labels stay)."""
    study = get(tx, study_id)
    _registered(study, participant)
    # studies made before consent was recorded have no text to agree to; every other one does
    if study.consent and study.consent_of(participant) is None:
        raise Conflict(
            f"participant {participant} has no recorded consent: record it first "
            f"(POST /v1/studies/{study_id}/participants/{participant}/consent)",
            consent_versions=[c.version for c in study.consent],
        )
    if condition not in study.conditions:
        raise InvalidInput(f"study {study.name!r} has the conditions {', '.join(study.conditions)}, not {condition!r}")
    _has_stage(study, stage)
    _device(tx, token_name, "a trial runs on")
    running = study_rows.running_trial(tx.conn, token_name)
    if running is not None:
        raise Conflict(
            f"token {token_name} runs trial {running.id} already; end it first (POST /v1/trials/{running.id}/end)",
            running_trial=running.id,
        )
    trial_id = str(uuid.uuid4())
    cleared = _clear_room(tx) if clear_room else ()
    event = P.new_event(
        trial_id,
        StreamType.TRIAL,
        1,
        EventType.TRIAL_STARTED,
        P.TrialStarted(study_id, participant, condition, stage, token_name, participant_ends, practice, cleared),
    )
    [trial] = tx.record_as(TrialState, [event])
    return trial


def end_trial(tx: Tx, trial_id: str, restore: bool = False) -> TrialState:
    """Ended by an admin (the experimenter), or by its own token where the experimenter allowed it.
    ``restore`` (the experimenter's): the room goes back to how the trial's start found it — the
    beacons it cleared stand again, the ones made since are deleted (after the end: its metrics
    keep them)."""
    trial = get_trial(tx, trial_id)
    assert tx.actor is not None
    if tx.actor.role != Role.ADMIN and not (trial.participant_ends and tx.actor.name == trial.token_name):
        raise Forbidden("the experimenter ends this trial (it was started without letting the participant end it)")
    if restore and tx.actor.role != Role.ADMIN:
        raise Forbidden("the experimenter restores the room")
    if not trial.running:
        raise Conflict(f"trial {trial_id} ended at event {trial.ended_seq}")
    removed, back = [], []
    if restore:
        removed = [b for b in queries.list_beacons(tx.conn) if b.created_seq > trial.created_seq]
        cleared = set(trial.cleared)
        back = [b for b in queries.list_beacons(tx.conn, include_deleted=True) if b.deleted and b.id in cleared]
    ending = P.TrialEnded(tuple(b.id for b in back), tuple(b.id for b in removed))
    event = P.new_event(trial_id, StreamType.TRIAL, trial.version + 1, EventType.TRIAL_ENDED, ending)
    [ended] = tx.record_as(TrialState, [event])
    tx.record([decisions.delete_beacon(b) for b in removed] + [decisions.restore_beacon(b) for b in back])
    return ended


def current(tx: Tx, token_name: str) -> TrialState | None:
    """The trial running on a token, if any (what the Stage button shows)."""
    return study_rows.running_trial(tx.conn, token_name)


def heard(tx: Tx, command: P.CommandHeard) -> None:
    """Records a spoken command in the trial running on the caller's token, if one runs."""
    assert tx.actor is not None
    trial = study_rows.running_trial(tx.conn, tx.actor.name)
    if trial is not None:
        # what was said is the participant's: sealed with their key, never recorded open
        said = {"transcript": command.transcript, "reason": command.reason}
        sealed = personal.seal(tx.conn, trial.study_id, trial.participant, said)
        command = replace(command, transcript="", reason=None, sealed=sealed)
        tx.record([P.new_event(trial.id, StreamType.TRIAL, trial.version + 1, EventType.COMMAND_HEARD, command)])


def metrics(tx: Tx, trial: TrialState, study: StudyState | None = None) -> TrialMetrics:
    """What the trial cost and how close it came, from the log: to its end, or to now while it runs.
    ``study``: the trial's, when the caller has it already (a list of its trials)."""
    if study is None:
        study = get(tx, trial.study_id)
    [stage] = [s for s in study.stages if s.name == trial.stage]
    until = trial.ended_seq if trial.ended_seq is not None else recorder.head(tx.conn)
    # only what the metrics read: the token's own beacon events, and any others' on the beacons it
    # made (a busy lab's log between start and end is mostly neither)
    after = trial.created_seq
    mine = recorder.read(tx.conn, after=after, until=until, types=_BEACON_EVENTS, actor=trial.token_name)
    made = sorted({e.stream_id for e in mine if e.type is EventType.BEACON_CREATED})
    theirs = recorder.read(tx.conn, after=after, until=until, types=_BEACON_EVENTS, stream_ids=made) if made else []
    window = sorted({e.seq: e for e in (*mine, *theirs)}.values(), key=lambda e: e.seq)
    end = trial.ended_at or utc_now()
    return trial_metrics(
        trial.token_name, trial.created_at, end, window, trial.commands, stage.targets, study.count_ignored
    )


def answer(
    tx: Tx,
    study_id: str,
    participant: str,
    condition: str,
    instrument: Q.Instrument,
    given: Sequence[int | None],
    given_pairs: Sequence[str | None] | None = None,
    text: str = "",
) -> P.QuestionnaireAnswered:
    """Scores and records an answer sheet. An admin enters any; a participant's device the sheets
    of the participant whose trial it ran last, or whose step it was sent (they answer where they
    worked). An item left unanswered (None) refuses the sheet, naming it. ``condition``: the one a
    SUS or NASA-TLX answers about; "" for the sheets answered once per participant. ``text``: the
    overall questionnaire's free answer."""
    Q.answered(instrument, given, given_pairs)
    answers = [a for a in given if a is not None]
    pairs = None if given_pairs is None else [c for c in given_pairs if c is not None]
    study = get(tx, study_id)
    if not any(p.code == participant for p in study.participants):
        raise NotFound(f"no participant {participant} in study {study.name!r}")
    once = instrument in Q.PER_PARTICIPANT
    if once and condition:
        raise InvalidInput(f"the {instrument.value} sheet is answered once per participant, for no condition")
    if not once and condition not in study.conditions:
        raise InvalidInput(f"study {study.name!r} has the conditions {', '.join(study.conditions)}, not {condition!r}")
    if text and instrument is not Q.Instrument.OVERALL:
        raise InvalidInput("only the overall questionnaire takes a free answer")
    _not_withdrawn(study, participant)
    assert tx.actor is not None
    if tx.actor.role != Role.ADMIN:
        mine = [t for t in study_rows.trials_of(tx.conn, study_id) if t.token_name == tx.actor.name]
        sent = study.prompt_for(tx.actor.name)
        if not (mine and mine[-1].participant == participant) and not (sent and sent.participant == participant):
            raise Forbidden(
                f"this device may enter the answers of the participant whose trial it ran last or whose sheet it was "
                f"sent, not {participant}"
            )
    score = _scored(study, instrument, answers, pairs)
    sheet = P.QuestionnaireAnswered(
        participant, condition, instrument.value, tuple(answers), score.score, tuple(pairs or ()), score.raw, text
    )
    # the answers are the participant's: recorded sealed with their key (personal.py)
    answered = {"answers": list(answers), "score": score.score, "pairs": list(pairs or ()), "raw": score.raw}
    if text:
        answered["text"] = text
    sealed = replace(
        sheet,
        answers=(),
        score=0.0,
        pairs=(),
        raw=None,
        text="",
        sealed=personal.seal(tx.conn, study_id, participant, answered),
    )
    tx.record([P.new_event(study_id, StreamType.STUDY, study.version + 1, EventType.QUESTIONNAIRE_ANSWERED, sealed)])
    return sheet


def _scored(study: StudyState, instrument: Q.Instrument, answers: list[int], pairs: list[str] | None) -> Q.Score:
    """The sheet's score; the once-per-participant sheets are checked and score 0 (no scale)."""
    match instrument:
        case Q.Instrument.SUS:
            if pairs:
                raise InvalidInput("SUS has no pairwise choices")
            return Q.sus(answers)
        case Q.Instrument.NASA_TLX:
            if study.tlx is not None and (study.tlx == "weighted") != bool(pairs):
                wanted = "with its 15 pairwise choices" if study.tlx == "weighted" else "without pairwise choices"
                raise InvalidInput(f"this study's NASA-TLX is {study.tlx}: answer it {wanted}")
            return Q.nasa_tlx(answers, pairs or None)
        case Q.Instrument.DEMOGRAPHICS:
            Q.demographics(answers)
        case Q.Instrument.OVERALL:
            Q.overall(answers, study.conditions)
    if pairs:
        raise InvalidInput(f"the {instrument.value} sheet has no pairwise choices")
    return Q.Score(0.0)


def opened(tx: Tx, study: StudyState) -> StudyState:
    """The study with its sheets unsealed; a withdrawn participant's are gone."""
    sheets = []
    for s in study.sheets:
        if s.sealed is None:
            sheets.append(s)
            continue
        fields = personal.unseal(tx.conn, study.id, s.participant, s.sealed)
        if fields is not None:
            got = (tuple(fields["answers"]), fields["score"], tuple(fields["pairs"]), fields["raw"])
            answers, score, pairs, raw = got
            text = str(fields.get("text", ""))
            sheets.append(replace(s, answers=answers, score=score, pairs=pairs, raw=raw, text=text, sealed=None))
    return replace(study, sheets=tuple(sheets))


def opened_trial(tx: Tx, trial: TrialState) -> TrialState:
    """The trial with what was said in it unsealed; a withdrawn participant's words read as forgotten."""
    commands = []
    for c in trial.commands:
        if c.sealed is None:
            commands.append(c)
            continue
        fields = personal.unseal(tx.conn, trial.study_id, trial.participant, c.sealed)
        if fields is None:
            commands.append(replace(c, transcript="", reason=personal.FORGOTTEN, sealed=None))
        else:
            commands.append(replace(c, transcript=fields["transcript"], reason=fields["reason"], sealed=None))
    return replace(trial, commands=tuple(commands))


@dataclass(frozen=True, slots=True)
class Forgotten:
    participant: str
    key_destroyed: bool
    answers_dropped: int  # stored answers of requests that recorded the participant's words or sheets


def forget(tx: Tx, study_id: str, participant: str) -> Forgotten:
    """A participant withdraws: their key is destroyed (what was sealed with it is unreadable in
    the log and every copy of it), the stored answers of the requests that recorded their words or
    sheets are dropped (those answers quote them), and the study records the withdrawal; their
    trials' counts and errors stay, under their code."""
    study = get(tx, study_id)
    if not any(p.code == participant for p in study.participants):
        raise NotFound(f"no participant {participant} in study {study.name!r}")
    _not_withdrawn(study, participant)
    theirs = [t.id for t in study_rows.trials_of(tx.conn, study_id) if t.participant == participant]
    spoken = recorder.read(tx.conn, types=[EventType.COMMAND_HEARD.value], stream_ids=theirs) if theirs else []
    sheets = [
        e.seq
        for e in recorder.read(tx.conn, types=[EventType.QUESTIONNAIRE_ANSWERED.value], stream_ids=[study_id])
        if e.payload.get("participant") == participant
    ]
    dropped = idempotency.forget_answers(tx.conn, [e.seq for e in spoken] + sheets)
    destroyed = participant_keys.destroy(tx.conn, study_id, participant)
    event = P.new_event(
        study_id,
        StreamType.STUDY,
        study.version + 1,
        EventType.PARTICIPANT_WITHDRAWN,
        P.ParticipantWithdrawn(participant),
    )
    tx.record([event])
    return Forgotten(participant, destroyed, dropped)


def report_rows(tx: Tx, study_id: str) -> tuple[StudyState, list[TrialRow], list[SheetRow]]:
    """A study's ended trials with their metrics (and each one's place in its participant's
    order) and its answer sheets, as the report takes them."""
    study = opened(tx, get(tx, study_id))
    orders = {p.code: p.order for p in study.participants}
    rows = []
    for t in study_rows.trials_of(tx.conn, study_id):
        if t.running:
            continue
        order = orders.get(t.participant, ())
        n = order.index(t.condition) + 1
        commands = opened_trial(tx, t).commands
        rows.append(TrialRow(t.participant, t.condition, t.stage, n, metrics(tx, t, study), commands, t.practice))
    # one current sheet per participant, condition and instrument: one entered again replaces it
    current = {(s.participant, s.condition, s.instrument): s for s in study.sheets}
    sheets = [
        SheetRow(s.participant, s.condition, Q.Instrument(s.instrument), s.score, s.raw, s.answers, s.pairs, s.text)
        for s in current.values()
    ]
    return study, rows, sheets


def allocated(study: StudyState) -> Allocation:
    """The study's allocation as the report lists it."""
    people = tuple((p.code, p.slot, p.order, p.code in study.withdrawn) for p in study.participants)
    return Allocation(study.allocation_seed, people)


def study_report(tx: Tx, study_id: str) -> Report:
    """What the study's ended trials and current sheets come to, with the paper's figures beside."""
    study, trials, sheets = report_rows(tx, study_id)
    stages = [s.name for s in study.stages]
    return report(study.name, study.conditions, stages, trials, sheets, paper_study.figures(), allocated(study))


def report_zip(tx: Tx, study_id: str, write: ReportWriter) -> tuple[str, bytes]:
    """The study's report (every file ``mrpos study report`` writes) as one zip, and its file name."""
    found = study_report(tx, study_id)
    buffer = io.BytesIO()
    with tempfile.TemporaryDirectory() as tmp:
        files = write(Path(tmp), found)
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
            for f in files:
                z.write(f, f.name)
    name = re.sub(r"[^A-Za-z0-9_-]+", "-", found.name).strip("-") or "study"
    return f"{name}-report.zip", buffer.getvalue()
