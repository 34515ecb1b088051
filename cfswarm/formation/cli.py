"""`cfswarm fly --mission formation-*` and `cfswarm formation compare`: the formation study from the command line."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cfswarm.formation.flight import FormationTrace, fly_formation
from cfswarm.formation.mission_file import FormationMission, load_formation_mission
from cfswarm.formation.network import COUPLED, DESIGNS, SEPARATED
from cfswarm.formation.record import FormationRecorder
from cfswarm.formation.verdict import FormationOutcome, error_norm, judge, summary_lines
from cfswarm.landing_signals import LandingSignals, interrupt_reason
from cfswarm.mission import MissionError

if TYPE_CHECKING:
    from cfswarm.viz.formation_view import FormationViz

EXIT_OK, EXIT_MISSED = 0, 3
COMPARE_MISSION = "formation-leader-follower"


def open_viz(target: str | None, mission: FormationMission) -> "FormationViz | None":
    """The Rerun view of the flight, or None for --viz none."""
    if target in (None, "none"):
        return None
    from cfswarm.viz.flight_view import VizError
    from cfswarm.viz.formation_view import FormationViz, graph_edges

    try:
        return FormationViz(target, mission.name, graph_edges(mission.graph.neighbours), mission.leader,
                            mission.obstacles.centers, mission.obstacles.radii, mission.path.waypoints,
                            mission.obstacles.influence_m)
    except VizError as exc:
        raise MissionError("--viz", None, str(exc)) from None


def fly(mission: FormationMission, recorder: FormationRecorder | None, viz: "FormationViz | None",
        realtime: bool) -> FormationTrace:
    """Fly, recording every sample and showing it; the record is closed with the flight's outcome."""
    followers = np.ones(mission.n_agents, dtype=bool)
    followers[mission.leader] = False

    def on_sample(t: float, phase: str, columns: dict) -> None:
        if recorder is not None:
            recorder.append(t, phase, columns)
        if viz is not None:
            viz.log_sample(t, columns, (columns["clearance"] < mission.obstacles.influence_m) & followers)

    return fly_formation(mission, on_sample, realtime)


def command_fly_formation(args: argparse.Namespace, signals: LandingSignals) -> int:
    """`cfswarm fly --sim --mission formation-...`: fly in-process, print the summary, write the record; exit 0 met, 3 missed."""
    from cfswarm.cli import DEFAULT_RECORD_DIR, record_stamp, record_stem
    from cfswarm.output_path import check_writable

    if args.uris:
        raise MissionError("--uris", None, "a formation mission flies its LPV unicycles in-process: use --sim")
    if args.agent_model:
        raise MissionError("--agent-model", None, "a formation mission's agents are the DT LPV unicycles (3.11); drop it")
    mission = load_formation_mission(args.mission).with_overrides(seed=args.seed, duration_s=args.duration)
    if args.viz not in (None, "none", "live"):
        check_writable(args.viz, "--viz", overwrite=True)
    if args.record:
        path = Path(check_writable(args.record, "--record", overwrite=args.force))
    else:
        DEFAULT_RECORD_DIR.mkdir(exist_ok=True)
        path = DEFAULT_RECORD_DIR / f"{record_stem(mission.name)}-{record_stamp()}.arrows"
    try:
        recorder = FormationRecorder(path, mission.raw, mission.seed, overwrite=args.force)
    except OSError as exc:
        raise MissionError(path, "--record", f"cannot be created ({exc.strerror or exc})") from None
    viz = None
    try:
        viz = open_viz(args.viz, mission)
    except BaseException:
        recorder.discard()
        raise
    ending = "ended by an error"
    try:
        if not args.quiet:
            print(f"flying {mission.name}: {mission.n_agents} agents, {mission.design} design, "
                  f"{mission.duration_s:.0f} s", file=sys.stderr)
        trace = fly(mission, recorder, viz, realtime=not args.fast)
        outcome = judge(trace, mission.success, mission.offsets)
        ending = f"completed, {'met' if outcome.met else 'missed'}"
    except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM (Terminated): the record says so and ends whole
        ending = f"aborted: {interrupt_reason(exc)}"
        raise
    finally:
        signals.hold()
        recorder.close(ending)
        if viz is not None:
            viz.close()
    print("\n".join(summary_lines(mission.name, mission.design, mission.seed, outcome)))
    print(f"record: {path}")
    return EXIT_OK if outcome.met else EXIT_MISSED


def add_parser(commands: argparse._SubParsersAction) -> None:
    """`cfswarm formation compare`."""
    formation = commands.add_parser("formation", help="the chapter-4 formation study (15 LPV unicycles, Figure 4.6)")
    sub = formation.add_subparsers(dest="formation_command", required=True, metavar="SUBCOMMAND")
    compare = sub.add_parser(
        "compare", help="fly the coupled and the separated design and compare their formation errors",
        description="Fly one formation mission with both designs, the coupled controller (4.24) and the information "
                    "flow filter (4.22) with the local controller (4.23), from the same starts (same seed), and print "
                    "Figure 4.9's l2 norm of the formation error summarised while obstacles are avoided and over the "
                    "whole follow phase, the least follower clearance to an obstacle and the least distance between "
                    "two followers; write a PNG of the error over time for both.",
        epilog="Exit codes: 0 compared; 2 bad input. Takes about a minute: two 15-agent flights of 27,000 samples.")
    compare.add_argument("--mission", default=COMPARE_MISSION, metavar="NAME|FILE",
                         help=f"formation mission whose scene both designs fly (default {COMPARE_MISSION})")
    compare.add_argument("--seed", type=int, help="override the mission's seed (the starts and headings)")
    compare.add_argument("--duration", type=float, metavar="S", help="override the mission's duration")
    compare.add_argument("--png", default="formation-error.png", metavar="PATH",
                         help="figure of the formation error over time (default formation-error.png)")
    compare.add_argument("--records", metavar="DIR", help="also write each design's flight record into DIR")
    compare.set_defaults(func=command_compare)


def table_lines(outcomes: dict[str, FormationOutcome]) -> list[str]:
    """The comparison as a fixed-width table, one column per design."""
    rows = [("||e||_2 mean while avoiding (m)", "avoiding_mean"), ("||e||_2 peak while avoiding (m)", "avoiding_peak"),
            ("||e||_2 mean following (m)", "follow_mean"), ("||e||_2 peak following (m)", "follow_peak"),
            ("||e||_2 final (m)", "final"), ("time avoiding (s)", "avoiding_s"),
            ("min clearance to obstacles (m)", "min_clearance"), ("min distance between followers (m)", "min_separation"),
            ("final distance from place (m)", "final_place")]
    lines = [f"{'':34s}" + "".join(f"{design:>12s}" for design in outcomes)]
    for label, key in rows:
        lines.append(f"{label:34s}" + "".join(f"{getattr(o, key):12.3f}" for o in outcomes.values()))
    return lines


def plot(traces: dict[str, FormationTrace], mission: FormationMission, png: str) -> None:
    """Figure 4.9: the l2 norm of the formation error over time, one line per design, avoidance shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(8, 4))
    for design, trace in traces.items():
        axes.plot(trace.t, error_norm(trace), label=f"{design} design")
        avoiding = trace.avoiding.any(axis=1)
        axes.fill_between(trace.t, 0, 1, where=avoiding, transform=axes.get_xaxis_transform(), alpha=0.08,
                          color="C0" if design == COUPLED else "C1", step="mid")
    axes.axvline(mission.path.hold_s, color="grey", linewidth=0.8, linestyle=":")
    axes.set_xlabel("t (s)")
    axes.set_ylabel("||e_f||_2 (m)")
    axes.set_title(f"{mission.name}, seed {mission.seed}: formation error (shaded: a follower avoids an obstacle)")
    axes.legend()
    figure.tight_layout()
    figure.savefig(png, dpi=120)
    plt.close(figure)


def command_compare(args: argparse.Namespace) -> int:
    """Fly both designs from one seed, print the table, write the PNG (and the records with --records)."""
    from cfswarm.output_path import check_writable

    base = load_formation_mission(args.mission).with_overrides(seed=args.seed, duration_s=args.duration)
    png = check_writable(args.png, "--png", overwrite=True)
    if args.records and not Path(args.records).is_dir():
        raise MissionError("--records", None, f"{args.records} is not a folder; create it first")
    traces, outcomes = {}, {}
    for design in DESIGNS:
        mission = base.with_overrides(design=design)
        recorder = None
        if args.records:
            path = Path(args.records) / f"{base.name}-{design}-seed{base.seed}.arrows"
            recorder = FormationRecorder(path, mission.raw, mission.seed, overwrite=True)
        try:
            traces[design] = fly(mission, recorder, None, realtime=False)
        finally:
            if recorder is not None:
                recorder.close("completed")
        outcomes[design] = judge(traces[design], mission.success, mission.offsets)
    print(f"{base.name}, seed {base.seed}, {base.n_agents} agents, {base.duration_s:.0f} s")
    print("\n".join(table_lines(outcomes)))
    coupled, separated = outcomes[COUPLED].avoiding_mean, outcomes[SEPARATED].avoiding_mean
    if np.isnan(coupled) or np.isnan(separated):
        print("no comparison while avoiding: some design's followers never came within an obstacle's reach")
    else:
        print(f"lower mean formation error while avoiding: {COUPLED if coupled < separated else SEPARATED} design")
    plot(traces, base, png)
    print(f"figure: {png}")
    return EXIT_OK
