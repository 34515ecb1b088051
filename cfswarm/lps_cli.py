"""`cfswarm lps list|configure` (Loco Positioning nodes over USB) and `cfswarm sim lps-node` (an emulated one).

Exit codes: 0 done and read back; 1 a node failed (no answer, a wrong answer, not stored; nothing left
half-written); 2 bad arguments or anchor file.
"""

from __future__ import annotations

import argparse
import math
import sys

from cfswarm.lps_console import (
    DEFAULT_TIMEOUT_S,
    ConfigureResult,
    LpsNodeError,
    NodeState,
    configure_node,
    firmware_mode,
    read_node,
    usb_nodes,
)
from firmware_params import AnchorLayout, ConfigError, load_anchors
from firmware_params.anchors import MAX_ANCHOR_ID, MAX_COORDINATE_M

MODES = ("anchor", "tag", "sniffer")
RANGINGS = ("twr", "tdoa2", "tdoa3")
MAX_TIMEOUT_S = 60.0
EXIT_OK, EXIT_NODE_FAILED = 0, 1


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register `lps list` and `lps configure`."""
    lps = commands.add_parser("lps", help="set up Loco Positioning nodes over USB: list them, configure id and mode",
                              description="Talk to Loco Positioning nodes plugged in by USB, through their serial "
                                          "console (lps-node-firmware's menu).")
    sub = lps.add_subparsers(dest="lps_command", required=True, metavar="SUBCOMMAND")
    listing = sub.add_parser("list", help="every node on USB with its id, mode, firmware and stored position",
                             epilog="Exit codes: 0 every node answered; 1 none found or one failed.")
    listing.add_argument("--port", action="append", metavar="PORT",
                         help="a node's serial port (repeatable; default: every Loco Positioning node on USB)")
    listing.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT_S, metavar="S",
                         help=f"seconds to wait for each answer (default {DEFAULT_TIMEOUT_S:g})")
    listing.set_defaults(func=command_list)

    configure = sub.add_parser(
        "configure", help="store a node's id and mode (anchor, tag or sniffer; TWR, TDoA2 or TDoA3), read back",
        description="Store a node's id and UWB mode over its USB console and read both back; all or nothing. "
                    "The node runs them after a restart. With --anchors FILE, walk through every anchor of an anchor "
                    "file, asking for each node to be plugged in in turn.",
        epilog="Exit codes: 0 stored and read back; 1 a node failed (nothing half-written); 2 bad arguments.")
    configure.add_argument("--port", metavar="PORT", help="the node's serial port, e.g. /dev/ttyACM0 "
                                                           "(default: the one Loco Positioning node on USB)")
    configure.add_argument("--id", type=int, help=f"node id 0..{MAX_ANCHOR_ID} (ids above 9 need firmware 2018.01+)")
    configure.add_argument("--mode", choices=MODES, help="anchor, tag (TWR only) or sniffer")
    configure.add_argument("--ranging", choices=RANGINGS, help="twr, tdoa2 or tdoa3 (not for a sniffer)")
    configure.add_argument("--position", type=float, nargs=3, metavar=("X", "Y", "Z"),
                           help="the anchor's measured position in metres: checked against what the node stores "
                                "(no node firmware takes a position over USB; cfswarm fly sends it over the air)")
    configure.add_argument("--anchors", metavar="FILE", help="anchor file (firmware_params/anchors/*.yaml): "
                                                             "configure each of its anchors in turn")
    configure.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT_S, metavar="S",
                           help=f"seconds to wait for each answer (default {DEFAULT_TIMEOUT_S:g})")
    configure.set_defaults(func=command_configure)


def add_sim_parser(sim_commands: argparse._SubParsersAction) -> None:
    """Register `sim lps-node`."""
    node = sim_commands.add_parser(
        "lps-node", help="an emulated Loco Positioning node on a pseudo-terminal",
        description="Serve an emulated Loco Positioning node's USB console on a pseudo-terminal and print its path. "
                    "Closing the port stands for unplugging it: it restarts with what it stored.")
    node.add_argument("--id", type=int, default=0, help=f"its stored id 0..{MAX_ANCHOR_ID} (default 0)")
    node.add_argument("--mode", type=int, default=0, help="its stored mode index: 0 TWR anchor, 1 TWR tag, "
                                                          "2 sniffer, 3 TDoA2 anchor, 4 TDoA3 anchor (default 0)")
    node.add_argument("--position", type=float, nargs=3, metavar=("X", "Y", "Z"), help="a position it stores")
    node.add_argument("--firmware", choices=("2017.05", "2018.01", "2018.10"), default="2018.10",
                      help="console generation (2018.10: every release since; default)")
    node.add_argument("--fault", choices=("silent", "garbage", "no-store"),
                      help="misbehave: never answer, answer noise, or store nothing")
    node.set_defaults(func=command_sim_lps_node)


def _check_timeout(timeout: float) -> float:
    if not 0 < timeout <= MAX_TIMEOUT_S:  # also refuses NaN
        raise ConfigError("--timeout", None, f"must be seconds in (0, {MAX_TIMEOUT_S:g}], got {timeout}")
    return timeout


def _check_id(node_id: int | None) -> int:
    if node_id is None:
        raise ConfigError("--id", None, "is required (or give --anchors FILE)")
    if not 0 <= node_id <= MAX_ANCHOR_ID:
        raise ConfigError("--id", None, f"must be 0..{MAX_ANCHOR_ID}, got {node_id}")
    return node_id


def _check_position(position: list[float] | None) -> tuple[float, float, float] | None:
    if position is None:
        return None
    if not all(math.isfinite(v) and abs(v) <= MAX_COORDINATE_M for v in position):
        raise ConfigError("--position", None, f"must be three finite coordinates within +-{MAX_COORDINATE_M:g} m, "
                                              f"got {position}")
    return (position[0], position[1], position[2])


def _single_usb_node() -> str:
    ports = usb_nodes()
    if len(ports) != 1:
        found = ", ".join(ports) if ports else "none"
        raise LpsNodeError(f"expected one Loco Positioning node on USB, found {found}; plug in one, or give --port")
    return ports[0]


def command_list(args: argparse.Namespace) -> int:
    timeout = _check_timeout(args.timeout)
    ports = args.port or usb_nodes()
    if not ports:
        print("error: no Loco Positioning node on USB (Bitcraze AB, USB 0483:5740); plug one in or give --port",
              file=sys.stderr)
        return EXIT_NODE_FAILED
    rows, failed = [("PORT", "ID", "MODE", "FIRMWARE", "STORED POSITION")], False
    for port in ports:
        try:
            rows.append(_row(read_node(port, timeout)))
        except LpsNodeError as exc:
            rows.append((port, "-", f"error: {exc}", "-", "-"))
            failed = True
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    for row in rows:
        print("  ".join(cell.ljust(width) for cell, width in zip(row, widths)) + "  " + row[4])
    return EXIT_NODE_FAILED if failed else EXIT_OK


def _row(state: NodeState) -> tuple[str, str, str, str, str]:
    mode = state.running_mode or "?"
    stored = state.modes[state.stored_mode] if state.stored_mode is not None else None
    if stored is not None and stored != mode:
        mode += f" ({stored} after a restart)"
    position = " ".join(f"{v:g}" for v in state.position) if state.position else "none"
    return (state.port, "?" if state.node_id is None else str(state.node_id), mode, state.firmware, position)


def command_configure(args: argparse.Namespace) -> int:
    timeout = _check_timeout(args.timeout)
    if args.anchors:
        if any(value is not None for value in (args.id, args.mode, args.ranging, args.position)):
            raise ConfigError("--anchors", None, "takes ids, mode and positions from the file; "
                                                 "leave out --id, --mode, --ranging and --position")
        return _walk_anchors(args.anchors, args.port, timeout)
    node_id = _check_id(args.id)
    if args.mode is None:
        raise ConfigError("--mode", None, "is required: anchor, tag or sniffer (or give --anchors FILE)")
    mode_name = firmware_mode(args.mode, args.ranging)
    position = _check_position(args.position)
    try:
        port = args.port or _single_usb_node()
        result = configure_node(port, node_id, mode_name, timeout, position, require_position=True)
    except LpsNodeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_NODE_FAILED
    print(_configured(port, node_id, mode_name, result))
    return EXIT_OK


def _configured(port: str, node_id: int, mode_name: str, result: ConfigureResult) -> str:
    wrote = ", ".join(result.written)
    text = (f"{port}: node {node_id}, {mode_name}: wrote {wrote}, read back from its EEPROM; "
            "restart it (unplug it or press its reset button) to run it")
    return text + (f"\n  {result.position_note}" if result.position_note else "")


def _walk_anchors(path: str, port: str | None, timeout: float) -> int:
    """Ask for each anchor's node in turn on stdin and configure it; 0 only if every anchor was configured."""
    layout = load_anchors(path)
    mode_name = firmware_mode("anchor", layout.mode)
    print(f"{layout.count} anchors in {path}, {layout.mode.upper()} ({mode_name}). Plug in each node by USB when "
          "asked; after each one, unplug it.")
    done, skipped = [], []
    order = sorted(range(layout.count), key=lambda i: int(layout.ids[i]))
    for index in order:
        anchor_id = int(layout.ids[index])
        position = tuple(float(v) for v in layout.positions[index])
        shown = ", ".join(f"{v:g}" for v in position)
        prompt = f"anchor {anchor_id} at ({shown}) m: plug in its node, then Enter (s: skip, q: quit): "
        while True:
            print(prompt, end="", flush=True)
            answer = sys.stdin.readline()
            if not answer:
                print("\nstdin closed")
                return _summary(layout, done, skipped)
            answer = answer.strip().lower()
            if answer == "q":
                return _summary(layout, done, skipped)
            if answer == "s":
                skipped.append(anchor_id)
                break
            try:
                node_port = port or _single_usb_node()
                result = configure_node(node_port, anchor_id, mode_name, timeout, position)
            except (LpsNodeError, ConfigError) as exc:  # a port not there yet is a node not plugged in yet
                print(f"  not configured: {exc}\n  fix it and press Enter to try again")
                continue
            print("  " + _configured(node_port, anchor_id, mode_name, result).replace("\n", "\n  "))
            done.append(anchor_id)
            break
    return _summary(layout, done, skipped)


def _summary(layout: AnchorLayout, done: list[int], skipped: list[int]) -> int:
    missing = [int(i) for i in sorted(layout.ids) if int(i) not in done]
    print(f"configured: {', '.join(map(str, done)) or 'none'}"
          + (f"; not configured: {', '.join(map(str, missing))}" if missing else "")
          + (f" (skipped: {', '.join(map(str, skipped))})" if skipped else ""))
    return EXIT_OK if not missing else EXIT_NODE_FAILED


def command_sim_lps_node(args: argparse.Namespace) -> int:
    from cfswarm.backend import serve_lps_node

    node_id = _check_id(args.id)
    if not 0 <= args.mode <= 9:
        raise ConfigError("--mode", None, f"must be a mode index 0..9, got {args.mode}")
    return serve_lps_node(node_id, args.mode, _check_position(args.position), args.firmware, args.fault)
