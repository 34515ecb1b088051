"""The `cfswarm` command: fly missions (simulated or real), serve emulated drones, replay records.

Exit codes: 0 the mission met its success criteria, 1 flight aborted or check failed, 2 bad input (nothing
flew), 3 the flight was safe and complete but missed its criteria, 130 Ctrl-C (SIGINT), 143 SIGTERM.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib.util
import re
import sys
from collections.abc import Sequence
from pathlib import Path


from cfswarm import __version__
from cfswarm.landing_signals import SIGTERM_REASON, LandingSignals, Terminated
from cfswarm.mission import AGENT_MODELS, MissionError, builtin_missions, load_mission
from cfswarm.output_path import check_writable
from firmware_params import ConfigError

EXIT_OK, EXIT_ABORTED, EXIT_BAD_INPUT, EXIT_MISSED, EXIT_INTERRUPTED, EXIT_TERMINATED = 0, 1, 2, 3, 130, 143
DEFAULT_RECORD_DIR = Path("flights")
RECORD_NAME_MAX = 64  # characters of the mission's name kept in a default record's file name


def build_parser() -> argparse.ArgumentParser:
    from cfswarm.formation.mission_file import builtin_formation_missions

    parser = argparse.ArgumentParser(
        prog="cfswarm",
        description="Ground station and SIL bridge for Crazyflie 2.1 swarms: scalar-field flocking "
                    "(source seeking, level tracking and monitoring) on simulated or real drones.",
        epilog="Start with: cfswarm fly --sim --fast   (the thesis's 3-drone source-seeking experiment)",
    )
    parser.add_argument("--version", action="version", version=f"cfswarm {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    fly = commands.add_parser(
        "fly", help="fly a mission on the simulated swarm (--sim) or on drones (--uris)",
        description="Fly a mission: connect, configure, preflight, take off, flock, land. The flight is "
                    "recorded; Ctrl-C (SIGINT) or SIGTERM lands every drone whatever signal handling the process "
                    "inherited, a second one emergency-stops them. The summary ends with the mission's verdict "
                    "against its success criteria ([mission.success]). A formation mission (formation-*, chapter 4) "
                    "flies its 15 LPV unicycles in-process with --sim instead, and prints its own summary.",
        epilog="Exit codes: 0 the mission met its criteria; 1 aborted (landed); 2 bad input, nothing flew; "
               "3 safe and complete but the criteria were missed; 130 Ctrl-C (SIGINT); 143 SIGTERM.")
    target = fly.add_mutually_exclusive_group(required=True)
    target.add_argument("--sim", action="store_true", help="fly the in-process simulated swarm")
    target.add_argument("--uris", metavar="URI,URI,...",
                        help="cflib URIs, one per agent in mission order: radio://0/80/2M/E7E7E7E701, usb://0, "
                             "serial://..., or udp://127.0.0.1:19850 for emulated drones (cfswarm sim serve)")
    fly.add_argument("--mission", default="source-seeking", metavar="NAME|FILE",
                     help=f"built-in mission ({', '.join(builtin_missions() + builtin_formation_missions())}) or a TOML "
                          "file (default: source-seeking)")
    fly.add_argument("--seed", type=int, help="override the mission's [sim] seed")
    fly.add_argument("--fast", action="store_true", help="simulate as fast as the machine allows (default: real time)")
    fly.add_argument("--duration", type=float, metavar="S", help="override the flocking duration in seconds")
    fly.add_argument("--agent-model", choices=AGENT_MODELS, help="override the mission's [sim] agent_model")
    fly.add_argument("--record", metavar="PATH",
                     help="flight record (.arrows), never overwritten; default flights/<mission>-<time>.arrows")
    fly.add_argument("--force", action="store_true", help="let --record overwrite an existing file")
    fly.add_argument("--viz", default="none", metavar="live|PATH.rrd|none",
                     help="watch live in the Rerun viewer, save a .rrd recording, or none (default)")
    fly.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                     help="seconds to wait for every drone to connect (default 10)")
    fly.add_argument("--quiet", action="store_true", help="print only the summary")
    fly.set_defaults(func=command_fly)

    sim = commands.add_parser("sim", help="emulated Crazyflies for cflib and cfclient")
    sim_commands = sim.add_subparsers(dest="sim_command", required=True, metavar="SUBCOMMAND")
    serve = sim_commands.add_parser(
        "serve", help="serve N emulated Crazyflies over UDP on 127.0.0.1",
        description="Serve emulated Crazyflie 2.1 drones (firmware 2026.08, CRTP 12) over UDP, one port per drone, "
                    "running the simulation in real time. Connect with cflib or cfswarm fly --uris udp://127.0.0.1:PORT.")
    serve.add_argument("--agents", type=int, help="number of drones (default: the mission's; alone, drones stand on a grid)")
    serve.add_argument("--base-port", type=int, default=19850, help="UDP port of drone 0; drone i at base+i (default 19850)")
    serve.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1, loopback only)")
    serve.add_argument("--mission", metavar="NAME|FILE",
                       help="take start positions, anchors and [sim] settings from a mission (default: source-seeking)")
    serve.add_argument("--seed", type=int, help="override the mission's [sim] seed")
    serve.set_defaults(func=command_sim_serve)
    from cfswarm import lps_cli

    lps_cli.add_sim_parser(sim_commands)

    replay = commands.add_parser(
        "replay", help="summarise, check or render a flight record",
        description="Without flags print the flight's summary. --check re-runs the flocking layer on the recorded "
                    "states and fails on the first reference that differs. --viz renders the flight in Rerun.")
    replay.add_argument("record", metavar="PATH", help="flight record (.arrows)")
    replay.add_argument("--check", action="store_true", help="recompute every reference and compare bit for bit")
    replay.add_argument("--viz", metavar="live|PATH.rrd", help="render the record in the Rerun viewer or to a file")
    replay.set_defaults(func=command_replay)
    lps_cli.add_parser(commands)
    from cfswarm import doctor

    doctor.add_parser(commands)

    if importlib.util.find_spec("cfswarm.lpv.cli") is not None:
        from cfswarm import certify_cli
        from cfswarm.lpv import cli as lpv_cli

        lpv_cli.add_parser(commands)
        certify_cli.add_certify_parser(commands)
    from cfswarm.campaign import cli as campaign_cli

    campaign_cli.add_parsers(commands)
    from cfswarm.formation import cli as formation_cli

    formation_cli.add_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (MissionError, ConfigError) as exc:
        print(f"error: {exc}\nnothing flew.", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Terminated:
        print("terminated (SIGTERM)", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _load(args: argparse.Namespace):
    mission = load_mission(args.mission)
    return mission.with_overrides(seed=args.seed, duration_s=args.duration, agent_model=args.agent_model)


def command_fly(args: argparse.Namespace) -> int:
    from cfswarm.formation.mission_file import is_formation_mission

    with LandingSignals() as signals:
        if is_formation_mission(args.mission):  # the chapter-4 study flies in-process, not through a Transport
            from cfswarm.formation.cli import command_fly_formation

            return command_fly_formation(args, signals)
        return _fly(args, signals)


def _fly(args: argparse.Namespace, signals: LandingSignals) -> int:
    from cfswarm.runner import MissionRunner
    from cfswarm.summary import flight_summary

    mission = _load(args)
    if args.uris:
        uris = [uri.strip() for uri in args.uris.split(",") if uri.strip()]
        if len(uris) != mission.n_agents:
            raise MissionError("--uris", None, f"{len(uris)} URIs for a mission of {mission.n_agents} agents")
        if len(set(uris)) != len(uris):
            raise MissionError("--uris", None, "duplicate URI: every drone needs its own")
        from cfswarm.radio_budget import check_radio_budget

        # before connecting: a swarm the Crazyradio cannot carry stays down
        check_radio_budget(uris, mission.rate_hz, emulated_radio=mission.sim.radio_budget)
    if not 0 < args.connect_timeout <= 3600:  # also refuses NaN; a drone not connected within an hour will not be
        raise MissionError("--connect-timeout", None, f"must be a number of seconds in (0, 3600], got {args.connect_timeout}")
    if args.viz not in (None, "none", "live"):
        check_writable(args.viz, "--viz", overwrite=True)
    recorder = _open_recorder(args, mission)
    try:
        viz = _open_viz(args.viz, mission, simulated=bool(args.sim))
        try:
            transport = _open_transport(args, mission)
        except BaseException:
            if viz is not None:
                viz.close()
            raise
    except BaseException:
        recorder.discard()  # nothing flew: no record of it
        raise
    try:
        result = MissionRunner(mission, transport, recorder, viz, None if args.quiet else sys.stderr,
                               args.connect_timeout).run()
    finally:
        signals.hold()
        recorder.close()
        transport.close()
        if viz is not None:
            viz.close()
    print(flight_summary(result))
    if args.viz not in (None, "none", "live"):
        print(f"visualization: {args.viz}  (open with: rerun {args.viz})")
    if result.abort_reason == SIGTERM_REASON:
        return EXIT_TERMINATED
    if result.abort_reason == "Ctrl-C from the pilot":
        return EXIT_INTERRUPTED
    if not result.completed:
        return EXIT_ABORTED
    return EXIT_OK if result.verdict is not None and result.verdict.met else EXIT_MISSED


def record_stem(name: str) -> str:
    """A mission's name as a file name inside flights/: letters, digits, '.', '_' and '-' only, capped in length.

    The name comes from a file, so it must not choose where the record goes (no separators, no '..', no NUL).
    """
    stem = re.sub(r"[^A-Za-z0-9._-]+", "_", name).lstrip(".")[:RECORD_NAME_MAX].rstrip(".")
    return stem or "flight"


def record_stamp() -> str:
    """The local time a default record's name carries, to the second."""
    return _dt.datetime.now().strftime("%Y%m%d-%H%M%S")


def _open_recorder(args: argparse.Namespace, mission):
    """The flight's recorder on a file it creates: --record PATH (replaced only with --force) or a new file in flights/."""
    from cfswarm.backend import record_metadata
    from cfswarm.record import Recorder

    extra = record_metadata(mission, simulated=bool(args.sim))
    if args.record:
        path = check_writable(args.record, "--record", overwrite=args.force)
        try:
            return Recorder(path, mission.raw, mission.sim.seed, extra, overwrite=args.force)
        except OSError as exc:  # created by another flight since the check
            raise MissionError(path, "--record", f"cannot be created ({exc.strerror or exc})") from None
    try:
        DEFAULT_RECORD_DIR.mkdir(exist_ok=True)
    except OSError as exc:
        raise MissionError(DEFAULT_RECORD_DIR, None, f"cannot hold flight records ({exc.strerror or exc}); "
                                                     "give --record PATH") from None
    stem = f"{record_stem(mission.name)}-{record_stamp()}"
    for attempt in range(1, 100):  # two flights started in one second get -2, -3, ...
        path = DEFAULT_RECORD_DIR / (f"{stem}.arrows" if attempt == 1 else f"{stem}-{attempt}.arrows")
        try:
            return Recorder(path, mission.raw, mission.sim.seed, extra)
        except FileExistsError:
            continue
        except OSError as exc:
            raise MissionError(path, None, f"cannot be created ({exc.strerror or exc}); give --record PATH") from None
    raise MissionError(DEFAULT_RECORD_DIR, None, f"99 records named {stem}-N.arrows already; give --record PATH")


def _open_transport(args: argparse.Namespace, mission):
    from cfswarm.backend import open_drones, open_simulated

    if args.sim:
        return open_simulated(mission, realtime=not args.fast)
    uris = [uri.strip() for uri in args.uris.split(",") if uri.strip()]
    return open_drones(uris, mission, args.connect_timeout)


def _open_viz(target: str | None, mission, simulated: bool):
    if target in (None, "none"):
        return None
    if target != "live" and not target.endswith(".rrd"):
        raise MissionError("--viz", None, f"expected live, a path ending in .rrd, or none; got {target!r}")
    from cfswarm.viz.flight_view import RerunViz, VizError
    from cfswarm.viz.from_record import scene_arguments

    try:
        return RerunViz(target, **scene_arguments(mission, simulated))
    except VizError as exc:
        raise MissionError("--viz", None, str(exc)) from None


def command_sim_serve(args: argparse.Namespace) -> int:
    from cfswarm.backend import serve_drones

    starts = config = anchors = None
    mission_name = args.mission if args.mission or args.agents is not None else "source-seeking"
    if mission_name:
        mission = load_mission(mission_name).with_overrides(seed=args.seed)
        starts, config, anchors = mission.starts, mission.sim, mission.anchors
        if args.agents is not None and args.agents != mission.n_agents:
            raise MissionError(mission_name, "agents", f"the mission has {mission.n_agents} agents, --agents says {args.agents}")
    argv = ["--base-port", str(args.base_port), "--host", args.host]
    if args.agents is not None:
        argv += ["--agents", str(args.agents)]
    return serve_drones(argv, starts, config, anchors)


def command_replay(args: argparse.Namespace) -> int:
    from cfswarm.replay import replay_command

    return replay_command(args.record, check=args.check, viz=args.viz)


if __name__ == "__main__":
    sys.exit(main())
