"""The ``mrpos`` command: serve the API, manage the database and tokens, run the demo."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from .domain.errors import DomainError

if TYPE_CHECKING:  # imported where a command needs them: `mrpos --help` stays light
    from pydantic_settings import BaseSettings

    from .store.tokens import TokenRepository


def _db(args: argparse.Namespace) -> Path | str:
    """A SQLite file (~ expanded, or sqlite:///path), or a PostgreSQL URL as given."""
    from .store.engine import parse_db

    return parse_db(args.db)


def _ready(db: Path | str) -> None:
    from .store.migrate import SchemaOutOfDate, ensure_current

    try:
        ensure_current(db)
    except SchemaOutOfDate as exc:
        sys.exit(f"mrpos: {exc}")


def cmd_serve(args: argparse.Namespace) -> None:
    from . import launch

    db = _db(args)
    _ready(db)
    cert, urls = launch.urls(args.host, args.port, args.tls, db)
    print(f"mrpos: serving {db} at {urls[0]}/ (the page; API docs at /docs)", flush=True)
    for line in [f"       also {extra}/" for extra in urls[1:]] + launch.describe_certificate(cert):
        print(line)
    launch.serve(db, args.host, args.port, args.log_level, cert)


def cmd_db_upgrade(args: argparse.Namespace) -> None:
    from .store import migrate

    migrate.upgrade(_db(args), args.revision)
    print(f"{_db(args)}: at schema revision {migrate.current_revision(_db(args))}")


def cmd_db_downgrade(args: argparse.Namespace) -> None:
    from .store import migrate

    migrate.downgrade(_db(args), args.revision)
    print(f"{_db(args)}: at schema revision {migrate.current_revision(_db(args)) or 'base (empty)'}")


def cmd_db_current(args: argparse.Namespace) -> None:
    from .store import migrate

    print(f"{_db(args)}: revision {migrate.current_revision(_db(args)) or 'none'}; head {migrate.head_revision()}")


def cmd_db_copy(args: argparse.Namespace) -> None:
    from .store.copy import copy_database
    from .store.engine import parse_db

    report = copy_database(parse_db(args.source), parse_db(args.target))
    counts = ", ".join(f"{n} {table}" for table, n in report.counts.items())
    print(f"copied {args.source} to {args.target} in {report.seconds:.1f} s: {counts}")
    print(f"event log SHA-256 {report.checksum} on both sides; projections rebuilt from the copied log")


def cmd_db_rebuild(args: argparse.Namespace) -> None:
    import time

    from .domain.events import Actor
    from .store import projector
    from .store.event_store import EventStore

    _ready(_db(args))
    store = EventStore(_db(args))
    started = time.perf_counter()
    with store.write(Actor("mrpos-cli", "admin")) as tx:
        world = projector.rebuild(tx.conn)
    print(
        f"rebuilt {len(world.labels)} labels and {len(world.beacons)} beacons from {world.seq} events "
        f"in {time.perf_counter() - started:.2f} s"
    )


def cmd_study_paper(args: argparse.Namespace) -> None:
    import uuid

    from .domain.events import Actor
    from .services import paper_study, studies
    from .store import queries
    from .store.event_store import EventStore

    _ready(_db(args))
    store = EventStore(_db(args))
    with store.write(Actor("mrpos-cli", "admin")) as tx:
        stages = paper_study.stages(queries.list_labels(tx.conn))
        study = studies.create(tx, str(uuid.uuid4()), args.name or paper_study.name(), paper_study.conditions(), stages)
    print(f"study {study.id}: {study.name}, conditions {', '.join(study.conditions)}")
    for stage in study.stages:
        spots = "; ".join(f"({t.position.x:.2f}, {t.position.z:.2f}) at {t.yaw_deg:g}°" for t in stage.targets)
        print(f"  {stage.name}: {spots}")


def cmd_study_report(args: argparse.Namespace) -> None:
    from .reports import files as report_files
    from .services import studies
    from .store.event_store import EventStore

    _ready(_db(args))
    store = EventStore(_db(args))
    with store.read() as tx:
        found = studies.study_report(tx, args.study_id)
    files = report_files.write(Path(args.out), found)
    trials, sheets = len(found.trials) + len(found.practice), len(found.sheets)
    print(f"{found.name}: {trials} trials, {sheets} answer sheets -> {len(files)} files in {args.out}")
    print(f"  open {Path(args.out) / 'report.html'}")


def cmd_study_forget(args: argparse.Namespace) -> None:
    from .domain.events import Actor
    from .services import studies
    from .store.event_store import EventStore

    _ready(_db(args))
    store = EventStore(_db(args))
    with store.write(Actor("mrpos-cli", "admin")) as tx:
        gone = studies.forget(tx, args.study_id, args.participant)
    store.scrub()
    key = "their key destroyed" if gone.key_destroyed else "nothing of theirs was sealed yet"
    print(f"participant {gone.participant} withdrawn: {key}; {gone.answers_dropped} stored answers dropped")


def _tokens(args: argparse.Namespace) -> TokenRepository:
    from .store.engine import make_engine
    from .store.tokens import TokenRepository

    _ready(_db(args))
    return TokenRepository(make_engine(_db(args)))


def cmd_token_create(args: argparse.Namespace) -> None:
    token = _tokens(args).create(args.name, args.role, replace=args.replace, robot_id=args.robot)
    print(
        f"token '{args.name}' (role {args.role}{f', robot {args.robot}' if args.robot else ''}) created; "
        "it is shown only now. "
        "Use it as: Authorization: Bearer <token>"
    )
    print(token)


def cmd_token_list(args: argparse.Namespace) -> None:
    rows = _tokens(args).list()
    if not rows:
        print("no tokens; create one with: mrpos token create --role admin --name NAME")
    for t in rows:
        status = f"revoked {t.revoked_at}" if t.revoked_at else "live"
        robot = f"robot {t.robot_id}" if t.robot_id else "any robot" if t.role.value == "daemon" else "-"
        print(f"{t.name}\t{t.role.value}\t{robot}\tcreated {t.created_at}\t{status}")


def cmd_token_revoke(args: argparse.Namespace) -> None:
    _tokens(args).revoke(args.name)
    print(f"token '{args.name}' revoked")


def cmd_openapi(args: argparse.Namespace) -> None:
    """The API's OpenAPI document, as /openapi.json serves it: clients generate their types from it."""
    import tempfile

    from .api import create_app
    from .settings import Settings
    from .store import migrate

    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "contract.db"  # the document needs an app, the app a database; nothing is kept
        migrate.upgrade(db)
        document = create_app(Settings(db=db, preload_models=False)).openapi()
    text = json.dumps(document, indent=1, sort_keys=True) + "\n"
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)


def cmd_demo(args: argparse.Namespace) -> None:
    from . import demo

    _ready(_db(args))
    demo.run(
        _db(args),
        Path(args.room) if args.room else demo.ROOM,
        args.host,
        args.port,
        args.log_level,
        args.tls,
        robot=not args.no_robot,
    )


def cmd_daemon(args: argparse.Namespace) -> None:
    import logging

    from mrpos.daemon.app import Daemon
    from mrpos.daemon.config import load

    logging.basicConfig(level=getattr(logging, args.log_level.upper()), format="%(asctime)s %(name)s %(message)s")
    try:
        settings = load(Path(args.config) if args.config else None, cli=args.settings(parsed_args=args))
    except FileNotFoundError as exc:
        sys.exit(f"mrpos daemon: {exc}")
    if not settings.token:
        sys.exit(
            "mrpos daemon: a daemon token is needed (--token or MRPOS_TOKEN); make one with "
            "mrpos token create --role daemon --name NAME --robot ID"
        )
    if settings.navigation == "kachaka":
        if args.ros_args:
            sys.exit("mrpos daemon: the kachaka mode speaks gRPC, not ROS; --ros-args do not apply")
    else:
        from mrpos.daemon import ros_params

        settings = ros_params.resolve(settings, args.ros_args)  # ROS parameters override the rest
    Daemon(settings).run()


def cmd_sim_robot(args: argparse.Namespace) -> None:
    from mrpos.daemon.sim_config import SimConfig
    from mrpos.daemon.sim_robot import run

    run(SimConfig(_cli_settings_source=args.settings(parsed_args=args)), args.ros_args)


def _settings_flags(parser: argparse.ArgumentParser, settings_cls: type[BaseSettings]) -> None:
    """One flag per field of ``settings_cls`` (--robot-id for robot_id, help from its description),
    parsed by pydantic-settings' CLI source: the flags are not declared twice."""
    from pydantic_settings import CliSettingsSource

    source: CliSettingsSource[object] = CliSettingsSource(
        settings_cls, root_parser=parser, cli_kebab_case=True, cli_avoid_json=True, cli_hide_none_type=True
    )
    parser.set_defaults(settings=source)


def build_parser() -> argparse.ArgumentParser:
    from mrpos.daemon.config import DaemonSettings
    from mrpos.daemon.sim_config import SimConfig

    from .settings import Settings

    env = Settings()  # MRPOS_* variables give the defaults; flags override them
    p = argparse.ArgumentParser(
        prog="mrpos",
        description="MRPoS: turn pointing + speech into robot goal poses (MR-beacons), stored as events.",
    )
    p.add_argument(
        "--db",
        default=str(env.db),
        help="SQLite database file, or postgresql://user@host/database (default: $MRPOS_DB or ./mrpos.db)",
    )
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add_server_options(sp: argparse.ArgumentParser) -> None:
        sp.add_argument(
            "--host",
            default=env.host,
            help=f"address to listen on (default {env.host}, $MRPOS_HOST); 0.0.0.0 serves the LAN (headsets on Wi-Fi)",
        )
        sp.add_argument("--port", type=int, default=env.port, help=f"TCP port (default {env.port}, $MRPOS_PORT)")
        sp.add_argument("--log-level", default=env.log_level, choices=["critical", "error", "warning", "info", "debug"])
        sp.add_argument(
            "--tls",
            action="store_true",
            help="serve HTTPS with a self-signed certificate for this machine's LAN addresses (made once, "
            "next to the database): phones and headsets need it for the microphone and WebXR",
        )

    s = sub.add_parser(
        "serve",
        help="serve the HTTP API",
        description="Serve the HTTP API (OpenAPI docs at /docs). "
        "An empty database is created at the current schema; an out-of-date one is refused.",
    )
    add_server_options(s)
    s.set_defaults(func=cmd_serve)

    d = sub.add_parser(
        "demo",
        help="the whole system on one machine: API, simulated robot, daemon",
        description="Seed the MRPoS paper's experiment room as labels (once), create fresh "
        "demo tokens, start the simulated Nav2 robot and the daemon, print the URLs and a headset "
        "token and serve the API. Ctrl-C stops all three.",
    )
    add_server_options(d)
    d.add_argument(
        "--room",
        default=None,
        help="room file with the labels to seed (default: the paper's room, shipped with mrpos)",
    )
    d.add_argument("--no-robot", action="store_true", help="serve the API only, without the simulated robot and daemon")
    d.set_defaults(func=cmd_demo)

    oa = sub.add_parser(
        "openapi",
        help="print the API's OpenAPI document",
        description="The OpenAPI document /openapi.json serves, without a server: clients/web generates its "
        "TypeScript types from it (ops/web-contract.sh).",
    )
    oa.add_argument("--out", help="write it to this file instead of standard output")
    oa.set_defaults(func=cmd_openapi)

    db = sub.add_parser("db", help="database schema and projections", description="Database schema and projections.")
    dbs = db.add_subparsers(dest="db_command", required=True, metavar="ACTION")
    u = dbs.add_parser("upgrade", help="apply migrations (to head by default)", description="Apply Alembic migrations.")
    u.add_argument("revision", nargs="?", default="head")
    u.set_defaults(func=cmd_db_upgrade)
    dn = dbs.add_parser(
        "downgrade",
        help="revert migrations (to base by default: drops everything)",
        description="Revert Alembic migrations. 'base' drops every table.",
    )
    dn.add_argument("revision", nargs="?", default="base")
    dn.set_defaults(func=cmd_db_downgrade)
    c = dbs.add_parser("current", help="show the schema revision", description="Show the database's schema revision.")
    c.set_defaults(func=cmd_db_current)
    cp = dbs.add_parser(
        "copy",
        help="copy the whole history into another database (e.g. SQLite into PostgreSQL)",
        description="Copy every event (as stored), token and idempotency record from --from into --to, which "
        "must hold no events (it is migrated first), rebuild its projections and compare counts and a SHA-256 "
        "of the log. Databases: a file path, sqlite:///path or postgresql://user@host/database.",
    )
    cp.add_argument("--from", dest="source", required=True, help="the database to copy")
    cp.add_argument("--to", dest="target", required=True, help="the empty database to copy into")
    cp.set_defaults(func=cmd_db_copy)
    r = dbs.add_parser(
        "rebuild-projections",
        help="replay all events into fresh label/beacon tables",
        description="Replay the whole event log into fresh labels and beacons tables.",
    )
    r.set_defaults(func=cmd_db_rebuild)

    st = sub.add_parser(
        "study",
        help="run the paper's experiment: the preset study, and a study's report",
        description="Studies of ways to place robot goals (trials, metrics and answer sheets live in the log; "
        "the API under /v1/studies runs them).",
    )
    sts = st.add_subparsers(dest="study_command", required=True, metavar="ACTION")
    sp = sts.add_parser(
        "paper",
        help="create the paper's two-stage study in this room",
        description="Create the paper's study: Stage 1, one target facing the tissue box at 210°; Stage 2, "
        "three facing the chair, the coffee machine and the television at 0°, 90° and -90° (the room's "
        "labels of those names must exist, as in mrpos demo's room). Prints its id.",
    )
    sp.add_argument("--name", help="the study's name (default: the preset's)")
    sp.set_defaults(func=cmd_study_paper)
    sr = sts.add_parser(
        "report",
        help="write a study's report (CSV, box plots, report.html)",
        description="Write trials.csv, targets.csv, commands.csv, time_breakdown.csv, questionnaires.csv, "
        "questionnaire_items.csv, summary.csv, tests.csv (the paper's paired procedure between the first two "
        "conditions), box plots and report.html for a study's ended trials.",
    )
    sr.add_argument("study_id")
    sr.add_argument("--out", required=True, help="the folder to write into (made if missing)")
    sr.set_defaults(func=cmd_study_report)
    sf = sts.add_parser(
        "forget",
        help="a participant withdraws: forget their transcripts and answer sheets",
        description="Destroy the participant's key: their transcripts and answer sheets become unreadable in "
        "the log, its copies and replicas (the log stays append-only); the study records the withdrawal.",
    )
    sf.add_argument("study_id")
    sf.add_argument("participant", help="the participant's code")
    sf.set_defaults(func=cmd_study_forget)

    dm = sub.add_parser(
        "daemon",
        help="follow the backend and drive a robot to beacons (Nav2, /goal_pose or a Kachaka)",
        description="Runs next to the robot: follows the backend's events from a cursor kept on disk, sends "
        "goals for Go requests (Nav2's NavigateToPose, a /goal_pose message, or a Kachaka's move_to_pose), "
        "publishes beacon frames on /tf_static, reports navigation status and the robot's pose. Settings: "
        "these flags, then MRPOS_* variables (MRPOS_BACKEND, MRPOS_TOKEN, MRPOS_ROBOT_ID, ...), then --config "
        'FILE (TOML or JSON with the field names: robot_id = "kachaka-1").',
    )
    dm.add_argument("--config", help="TOML or JSON file with these settings")
    dm.add_argument("--log-level", default="info", choices=["error", "warning", "info", "debug"])
    _settings_flags(dm, DaemonSettings)
    dm.set_defaults(func=cmd_daemon)

    sr = sub.add_parser(
        "sim-robot",
        help="a simulated Nav2 robot (unicycle) for demos and tests",
        description="A NavigateToPose action server over a unicycle model, with feedback, cancel and "
        "preemption, broadcasting map -> odom -> base_link on /tf. Given a map (--map-file) it publishes it on "
        "/map, plans around its obstacles (A*) and publishes the plan on /plan, as Nav2 does; it is not Nav2.",
    )
    _settings_flags(sr, SimConfig)
    sr.set_defaults(func=cmd_sim_robot)

    t = sub.add_parser("token", help="API tokens", description="API tokens: only their hashes are stored.")
    ts = t.add_subparsers(dest="token_command", required=True, metavar="ACTION")
    tc = ts.add_parser(
        "create",
        help="create a token and print it (last line)",
        description="Create a token; it is printed once, as the last line.",
    )
    tc.add_argument(
        "--role",
        required=True,
        choices=["admin", "headset", "daemon", "viewer"],
        help="viewer: read; headset: edit labels/beacons, navigate; daemon: robot state; admin: all",
    )
    tc.add_argument("--name", required=True, help="who holds it; recorded as the actor of its changes")
    tc.add_argument("--replace", action="store_true", help="replace an existing token of that name")
    tc.add_argument(
        "--robot",
        metavar="ID",
        help="a daemon token for this robot only: its poses, map, path and navigation reports (403 for any other)",
    )
    tc.set_defaults(func=cmd_token_create)
    tl = ts.add_parser("list", help="list tokens (names, roles, status)", description="List tokens.")
    tl.set_defaults(func=cmd_token_list)
    tr = ts.add_parser("revoke", help="revoke a token at once", description="Revoke a token; it gets 401 at once.")
    tr.add_argument("name")
    tr.set_defaults(func=cmd_token_revoke)
    return p


def split_ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """(our arguments, ROS's): ROS's run from each ``--ros-args`` to a lone ``--`` or the end, as
    ``ros2 run`` and launch files pass them (``--ros-args -r __ns:=/robot1 -p robot_id:=r1``)."""
    ours: list[str] = []
    ros: list[str] = []
    inside = False
    for arg in argv:
        if arg == "--ros-args":
            inside = True
            ros.append(arg)
        elif inside and arg == "--":
            inside = False
        else:
            (ros if inside else ours).append(arg)
    return ours, ros


# Modules an install may lack by design, and what brings them (pyproject.toml's extras).
_ROBOT_SIDE = {"rclpy", "rcl_interfaces", "geometry_msgs", "action_msgs", "nav_msgs", "builtin_interfaces"}
_BUILT_HERE = {"nav2_msgs", "tf2_msgs"}


def missing_part(module: str) -> str:
    """What to install when ``module`` is missing: a robot computer has only mrpos[daemon]."""
    top = module.split(".")[0]
    if top == "kachaka_api":
        return "the kachaka mode needs kachaka-api: pip install 'mrpos[kachaka]'"
    if top in _BUILT_HERE:
        return f"{top} is not on PyPI: build it with ops/ros/build_interfaces.py, or use your ROS 2 Jazzy's"
    if top in _ROBOT_SIDE:
        return f"no ROS 2 here ({top}): pip install 'mrpos[daemon]', or source your ROS 2 Jazzy"
    return f"this install has no server ({top} is missing): pip install 'mrpos[server]'"


def main(argv: list[str] | None = None) -> None:
    ours, ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(ours)
    args.ros_args = ros_args
    if ros_args and args.command not in ("daemon", "sim-robot"):
        sys.exit(f"mrpos {args.command}: --ros-args are for mrpos daemon and mrpos sim-robot")
    try:
        args.func(args)
    except ModuleNotFoundError as exc:
        sys.exit(f"mrpos {args.command}: {missing_part(exc.name or '')}")
    except DomainError as exc:
        sys.exit(f"mrpos: {exc.detail}")
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
