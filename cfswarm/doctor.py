"""`cfswarm doctor`: every drone checked over cflib before a flight, one row per drone and one column per check.

Firmware and protocol, the Loco deck, battery at rest, the link, every anchor of the anchor file (heard, and its
outlier rate), the estimator, the flight params and the radio budget; under the table what to do for each
failure. Nothing flight-relevant is written: only the TDoA engine's log selectors, which are put back.
"""

from __future__ import annotations

import argparse
import math
import re
import struct
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cfswarm.mission import MissionError, load_mission
from firmware_params import AnchorLayout

CHECKS = ("firmware", "Loco deck", "battery", "link", "anchors", "estimator", "params", "radio")
# The release and protocol cfswarm is checked against: the emulator's firmware 2026.08 TOC; protocol 12 came with
# 2026.04 (crtp.h), the first release whose supervisor port cflib 0.1.34 arms and emergency-stops through.
MIN_RELEASE = (2026, 4)
MIN_PROTOCOL = 12
PORT_PLATFORM, CHANNEL_VERSION, VERSION_FIRMWARE = 13, 1, 0x01  # platformservice.c getFirmwareVersion
PORT_LINK, CHANNEL_ECHO = 15, 0  # crtpservice.c echoes 15/0
DOCTOR_PING = 0xD0  # the header byte of the doctor's echoes: cflib's own latency pings use 0 and ignore others
PINGS = 10
PING_INTERVAL_S = 0.02
ROUND_TRIP_MAX_MS = 20.0  # a 100 Hz setpoint stream needs its round trips well inside its 10 ms period, twice over
LINK_QUALITY_MIN = 90.0  # % of cflib's radio link quality (acked packets)
STATE_PERIOD_MS = 10
VARIANCE_PERIOD_MS = 100
VARIANCE_WINDOW = 10  # the last ten 10 Hz variance samples, as cflib's reset_estimator and cfswarm's configure
VARIANCE_SPREAD = 0.001
TDOA_STD_M = 0.15  # tdoa3.stddev, the firmware's TDoA measurement noise (TDOA_ENGINE_MEASUREMENT_NOISE_STD)
OUTLIER_GATE_M = 3 * TDOA_STD_M  # a TDoA sample further than this from the geometry is an outlier
OUTLIER_RATE_MAX = 0.1
MIN_TDOA_SAMPLES = 5
SELECTOR_SETTLE_S = 0.05  # samples right after tdoaEngine.logId changes may still belong to the previous pair
MEMORY_WAIT_S = 2.0
ANCHOR_EXTRA_WAIT_S = 2.0  # per anchor, beyond its slice of --listen, while its first MIN_TDOA_SAMPLES are late
# (a busy laptop or a crowded radio delays the selector's param write and the log packets): a verdict on too
# few samples would fail a healthy anchor
CLOSE_MARGIN_S = 5.0
STATE_VARIABLES = ("pm.vbat", "stateEstimate.x", "stateEstimate.y", "stateEstimate.z", "tdoaEngine.tdoa")
VARIANCE_VARIABLES = ("kalman.varX", "kalman.varY", "kalman.varZ")
LOG_SELECTORS = ("tdoaEngine.logId", "tdoaEngine.logOthrId")  # tdoaEngineInstance.c: which anchor pair tdoa logs
RELEASE = re.compile(r"(\d{4})\.(\d{1,2})(?:\.(\d+))?")


@dataclass(frozen=True)
class Check:
    """One cell of the table: passed or not, what it shows, and what to do when it failed."""

    ok: bool
    cell: str
    advice: str = ""


@dataclass(frozen=True)
class DoctorPlan:
    """What the drones are checked against: the mission's battery limit, flight params, anchors and rate."""

    uris: tuple[str, ...]
    preflight_battery_v: float
    params: dict[str, float]
    params_file: Path
    anchors: AnchorLayout
    rate_hz: float
    emulated_radio: bool
    listen_s: float
    connect_timeout_s: float


@dataclass
class Findings:
    """What one drone answered while it was probed (filled by cflib's callbacks, read once probing ended)."""

    console: list[str] = field(default_factory=list)
    release: str | None = None
    round_trips_ms: list[float] = field(default_factory=list)
    link_quality: list[float] = field(default_factory=list)
    states: list[tuple[float, ...]] = field(default_factory=list)  # (time, vbat, x, y, z, tdoa)
    variances: list[tuple[float, float, float]] = field(default_factory=list)
    active_anchors: list[int] | None = None
    tdoa: dict[int, list[float]] = field(default_factory=dict)  # anchor id -> residuals of its logged pair, m
    missing: list[str] = field(default_factory=list)  # log variables the drone's TOC lacks


def _release_tuple(release: str) -> tuple[int, int] | None:
    match = RELEASE.search(release)
    return (int(match.group(1)), int(match.group(2))) if match else None


def check_firmware(findings: Findings, protocol: int) -> Check:
    """The release (platform version answer, else the boot banner) and the CRTP protocol against the minimum."""
    release = findings.release
    if release is None:
        banner = re.search(r"Production release (\S+)", "".join(findings.console))
        release = banner.group(1) if banner else None
    wanted = f"{MIN_RELEASE[0]}.{MIN_RELEASE[1]:02d}"
    advice = (f"flash firmware {wanted} or newer (cfclient: Connect > Bootloader, or "
              "python -m cfloader flash cf2-<release>.zip stm32-fw -w <uri>)")
    version = _release_tuple(release) if release else None
    if version is None:
        return Check(False, f"? (proto {protocol})", f"the drone names no firmware release; {advice}")
    if version < MIN_RELEASE:
        return Check(False, f"{release} (proto {protocol})", f"firmware {release} is older than {wanted}; {advice}")
    if protocol < MIN_PROTOCOL:
        return Check(False, f"{release} (proto {protocol})", f"CRTP protocol {protocol} is below {MIN_PROTOCOL}; {advice}")
    return Check(True, f"{release} (proto {protocol})")


def check_deck(values: dict[str, str]) -> Check:
    """deck.bcLoco: 1 when the Loco deck driver found its deck at boot (locodeck.c)."""
    value = values.get("deck.bcLoco")
    if value is None:
        return Check(False, "no driver", "the firmware has no Loco deck driver (no deck.bcLoco); flash a standard build")
    if int(float(value)) != 1:
        return Check(False, "not found", "no Loco deck detected: power off, reseat the deck (pins straight, "
                                         "arrow forward) and power on again")
    return Check(True, "Loco")


def check_battery(findings: Findings, preflight_v: float) -> Check:
    """pm.vbat at rest (the median of the samples) against the mission's safety.preflight_battery_v."""
    volts = [state[1] for state in findings.states]
    if not volts:
        return Check(False, "no pm.vbat", "the drone sent no battery log; reboot it and run the doctor again")
    vbat = float(np.median(volts))
    if vbat < preflight_v:
        return Check(False, f"{vbat:.2f} V", f"battery {vbat:.2f} V is below safety.preflight_battery_v "
                                             f"({preflight_v:.2f} V): charge it or swap in a charged one")
    return Check(True, f"{vbat:.2f} V")


def check_link(findings: Findings, radio: bool) -> Check:
    """Echo round trips (all answered, the median within ROUND_TRIP_MAX_MS) and, on radio, cflib's link quality."""
    answered = len(findings.round_trips_ms)
    median = float(np.median(findings.round_trips_ms)) if answered else math.inf
    quality = findings.link_quality[-1] if findings.link_quality else None
    cell = f"{median:.1f} ms {answered}/{PINGS}" + (f" {quality:.0f}%" if quality is not None else "")
    if answered < PINGS:
        return Check(False, cell, f"{PINGS - answered} of {PINGS} echoes were lost: move the Crazyradio closer "
                                  "(USB extension cable), or pick a channel away from Wi-Fi (radio://0/80/... avoids "
                                  "channels 1-13's 2412-2472 MHz)")
    if median > ROUND_TRIP_MAX_MS:
        return Check(False, cell, f"round trip {median:.1f} ms is above {ROUND_TRIP_MAX_MS:g} ms: fewer drones or "
                                  "log blocks on this Crazyradio, or a USB port without a hub")
    if radio and quality is not None and quality < LINK_QUALITY_MIN:
        return Check(False, cell, f"link quality {quality:.0f}% is below {LINK_QUALITY_MIN:g}%: another channel "
                                  "(cfclient: Connect > Configure 2.x) or the dongle nearer the arena")
    return Check(True, cell)


def check_anchors(findings: Findings, anchors: AnchorLayout) -> Check:
    """Every anchor of the file in the drone's active anchor list (LOCO2) and its TDoA outlier rate low."""
    if findings.active_anchors is None:
        return Check(False, "no LOCO2", "the drone lists no anchors (no LOCO2 memory): is the Loco deck fitted?")
    problems, worst = [], 0.0
    for anchor_id in (int(a) for a in anchors.ids):
        residuals = findings.tdoa.get(anchor_id, [])
        if anchor_id not in findings.active_anchors:
            problems.append(f"anchor {anchor_id} is not heard: check it is powered (LED blinking), in TDoA3 "
                            "mode and within range (cfswarm lps list / configure)")
            continue
        if len(residuals) < MIN_TDOA_SAMPLES:
            problems.append(f"anchor {anchor_id}: only {len(residuals)} TDoA samples in its window; run the doctor "
                            "with a longer --listen")
            continue
        # about the median: the estimate's own error shifts a pair's expected value by the same amount for every sample
        rate = float(np.mean(np.abs(np.asarray(residuals) - np.median(residuals)) > OUTLIER_GATE_M))
        worst = max(worst, rate)
        if rate > OUTLIER_RATE_MAX:
            problems.append(f"anchor {anchor_id}: {rate:.0%} of its TDoA samples are outliers (> {OUTLIER_GATE_M:g} m "
                            "off): clear its line of sight (metal, people, walls close by) or check its position "
                            "in the anchor file")
    heard = sum(int(a) in findings.active_anchors for a in anchors.ids)
    cell = f"{heard}/{anchors.count} heard, {worst:.0%} out"
    return Check(not problems, cell, "; ".join(problems))


def check_estimator(findings: Findings) -> Check:
    """The Kalman position variances settled: the last ten 10 Hz samples spread by less than 0.001."""
    window = np.array(findings.variances[-VARIANCE_WINDOW:], dtype=float)
    if window.shape[0] < VARIANCE_WINDOW:
        return Check(False, f"{window.shape[0]} samples", "too few Kalman variance samples: run the doctor with a "
                                                           "longer --listen")
    spread = float((window.max(axis=0) - window.min(axis=0)).max())
    cell = f"var {float(window[-1].max()):.1e} m2"
    if not np.all(np.isfinite(window)) or spread >= VARIANCE_SPREAD:
        return Check(False, cell, "the position estimate has not converged: check the anchors are heard and their "
                                  "positions uploaded (cfswarm fly sends them), keep the drone still, then "
                                  "reset the estimator (kalman.resetEstimation)")
    return Check(True, cell)


def _as_stored(value: float, pytype: str) -> float:
    """`value` as a param of this struct type holds it (float32 rounding, integer truncation)."""
    if pytype in ("<f", "<d", "<e"):
        return float(np.frombuffer(struct.pack(pytype, float(value)), dtype=pytype)[0])
    return float(int(value))


def check_params(values: dict[str, str], types: dict[str, str], params: dict[str, float], params_file: Path) -> Check:
    """Each param of the flight param file as the drone holds it (read only; cfswarm fly writes them)."""
    differ = []
    for name, wanted in params.items():
        if name not in values:
            differ.append(f"{name} missing")
            continue
        held = float(values[name])
        if held != _as_stored(wanted, types[name]):
            differ.append(f"{name} = {values[name]}, file {wanted:g}")
    if differ:
        return Check(False, f"{len(differ)} differ", f"{'; '.join(differ)} ({params_file}): store the file's "
                                                      "values on the drone (cfclient: Parameters, persistent) or let "
                                                      "cfswarm fly write them before take-off")
    return Check(True, f"{len(params)} match")


def check_radio(uri: str, budgets: Sequence) -> Check:
    """The radio budget of the Crazyradio this drone shares (cfswarm.radio_budget)."""
    for budget in budgets:
        if any(link.uri == uri for link in budget.links):
            cell = f"{budget.needed_hz:.0f}/{budget.usable_hz:.0f} ex/s"
            if not budget.fits:
                return Check(False, cell, f"over the radio budget: {budget.describe()}; lower mission.rate_hz or "
                                          "add a Crazyradio (radio://1/...)")
            return Check(True, cell)
    return Check(True, "no radio")


class DroneProbe:
    """One drone probed over its cflib link: callbacks collect Findings, probe() runs the active measurements."""

    def __init__(self, link, plan: DoctorPlan):
        from cflib.crtp.crtpstack import CRTPPort

        self.link = link
        self.plan = plan
        self.findings = Findings()
        self.checks: list[Check] | None = None
        self.failure: str | None = None
        self._lock = threading.Lock()
        self._pings: dict[int, float] = {}
        self._selected_since = 0.0
        self._selected: int | None = None
        self._pair: tuple[int, int] | None = None
        self._enough = threading.Event()  # the selected anchor has MIN_TDOA_SAMPLES
        cf = link.cf
        cf.console.receivedChar.add_callback(self.findings.console.append)
        cf.add_port_callback(CRTPPort.PLATFORM, self._on_platform)
        cf.add_port_callback(CRTPPort.LINKCTRL, self._on_echo)
        cf.link_statistics.link_quality_updated.add_callback(self.findings.link_quality.append)

    def _on_platform(self, packet) -> None:
        data = bytes(packet.data)
        if packet.channel == CHANNEL_VERSION and data[:1] == bytes((VERSION_FIRMWARE,)):
            self.findings.release = data[1:].split(b"\0")[0].decode("ascii", errors="replace").strip()

    def _on_echo(self, packet) -> None:
        data = bytes(packet.data)
        if packet.channel != CHANNEL_ECHO or len(data) != 9 or data[0] != DOCTOR_PING:
            return
        sequence = int(struct.unpack("<Bd", data)[1])
        with self._lock:
            sent = self._pings.pop(sequence, None)
        if sent is not None:
            self.findings.round_trips_ms.append((time.monotonic() - sent) * 1000.0)

    def _on_state(self, timestamp: int, data: dict, config) -> None:
        sample = (time.monotonic(), *(float(data.get(name, math.nan)) for name in STATE_VARIABLES))
        self.findings.states.append(sample)
        with self._lock:
            selected, pair = self._selected, self._pair
            fresh = sample[0] - self._selected_since >= SELECTOR_SETTLE_S
        if selected is None or pair is None or not fresh or "tdoaEngine.tdoa" not in data:
            return
        # The engine logs a pair's last value until it is measured again, so a sample repeats at the log rate: the
        # outlier share is then weighted by time, which leaves the rate unbiased.
        residuals = self.findings.tdoa.setdefault(selected, [])
        tdoa = float(data["tdoaEngine.tdoa"])
        position = np.array(sample[2:5])
        first, other = (self.plan.anchors.position_of(a) for a in pair)
        expected = float(np.linalg.norm(position - other) - np.linalg.norm(position - first))
        residuals.append(tdoa - expected)
        if len(residuals) >= MIN_TDOA_SAMPLES:
            self._enough.set()

    def _on_variance(self, timestamp: int, data: dict, config) -> None:
        self.findings.variances.append(tuple(float(data[name]) for name in VARIANCE_VARIABLES))

    def probe(self) -> None:
        """Ask for the release, log, ping, read the active anchors and walk the anchor pairs; then judge."""
        try:
            self._probe()
        except Exception as exc:  # one drone's broken answer is its row's failure, never the whole doctor's
            self.failure = f"{type(exc).__name__}: {exc}"

    def _probe(self) -> None:
        from cflib.crazyflie.log import LogConfig
        from cflib.crazyflie.mem import MemoryElement

        cf = self.link.cf
        self.link.send_payload(PORT_PLATFORM, CHANNEL_VERSION, bytes((VERSION_FIRMWARE,)))
        log_toc = cf.log.toc
        blocks = []
        for name, period, variables, callback in (
                ("doctor_state", STATE_PERIOD_MS, STATE_VARIABLES, self._on_state),
                ("doctor_variance", VARIANCE_PERIOD_MS, VARIANCE_VARIABLES, self._on_variance)):
            config = LogConfig(name=name, period_in_ms=period)
            present = [v for v in variables if log_toc.get_element_by_complete_name(v) is not None]
            self.findings.missing.extend(v for v in variables if v not in present)
            for variable in present:
                config.add_variable(variable)
            if present:
                config.data_received_cb.add_callback(callback)
                cf.log.add_config(config)
                config.start()
                blocks.append(config)
        for sequence in range(PINGS):
            with self._lock:
                self._pings[sequence] = time.monotonic()
            self.link.send_payload(PORT_LINK, CHANNEL_ECHO, struct.pack("<Bd", DOCTOR_PING, float(sequence)))
            time.sleep(PING_INTERVAL_S)
        memories = cf.mem.get_mems(MemoryElement.TYPE_LOCO2)
        if memories:
            read = threading.Event()
            memories[0].update_active_id_list(lambda memory: read.set())
            if read.wait(MEMORY_WAIT_S):
                self.findings.active_anchors = [int(a) for a in memories[0].active_anchor_ids]
        self._walk_anchor_pairs()
        for config in blocks:
            config.stop()

    def _walk_anchor_pairs(self) -> None:
        """Point the TDoA engine's log at each anchor paired with another heard one for a slice of --listen, and
        longer (up to ANCHOR_EXTRA_WAIT_S) until it has the samples the outlier check needs."""
        cf = self.link.cf
        ids = [int(a) for a in self.plan.anchors.ids]
        slice_s = self.plan.listen_s / len(ids)
        has_selectors = all(cf.param.toc.get_element_by_complete_name(n) is not None for n in LOG_SELECTORS)
        if not has_selectors or "tdoaEngine.tdoa" in self.findings.missing:
            time.sleep(self.plan.listen_s)
            return
        saved = {name: cf.param.get_value(name) for name in LOG_SELECTORS}
        heard = self.findings.active_anchors or []
        try:
            for anchor_id in ids:
                partners = [a for a in ids if a != anchor_id and a in heard] or [a for a in ids if a != anchor_id]
                other = partners[0]
                cf.param.set_value(LOG_SELECTORS[0], str(anchor_id))
                cf.param.set_value(LOG_SELECTORS[1], str(other))
                with self._lock:
                    self._selected, self._pair = anchor_id, (anchor_id, other)
                    self._selected_since = time.monotonic()
                    self._enough.clear()
                time.sleep(slice_s)
                self._enough.wait(ANCHOR_EXTRA_WAIT_S)
        finally:
            with self._lock:
                self._selected = self._pair = None
            for name, value in saved.items():
                cf.param.set_value(name, str(value))

    def judge(self, budgets: Sequence) -> list[Check]:
        """The row of this drone, from what it answered."""
        cf = self.link.cf
        values = {name: cf.param.get_value(name) for name in [*self.plan.params, "deck.bcLoco"]
                  if cf.param.toc.get_element_by_complete_name(name) is not None}
        types = {name: cf.param.toc.get_element_by_complete_name(name).pytype for name in values}
        protocol = int(cf.platform.get_protocol_version())
        return [
            check_firmware(self.findings, protocol),
            check_deck(values),
            check_battery(self.findings, self.plan.preflight_battery_v),
            check_link(self.findings, self.link.uri.startswith("radio://")),
            check_anchors(self.findings, self.plan.anchors),
            check_estimator(self.findings),
            check_params(values, types, self.plan.params, self.plan.params_file),
            check_radio(self.link.uri, budgets),
        ]


def examine(plan: DoctorPlan, cache_dir: Path | None = None) -> list[tuple[str, list[Check] | None, str | None]]:
    """Connect to every drone at once, probe them together; per drone (uri, its checks or None, why not)."""
    from cfswarm.cflib_backend.link import DroneLink, close_all, run_on_links
    from cfswarm.cflib_backend.telemetry import Telemetry
    from cfswarm.cflib_backend.transport import default_cache_dir, init_cflib_drivers
    from cfswarm.radio_budget import radio_budgets

    budgets = radio_budgets(plan.uris, plan.rate_hz, emulated_radio=plan.emulated_radio)
    init_cflib_drivers()
    telemetry = Telemetry(len(plan.uris), STATE_PERIOD_MS)
    links = [DroneLink(i, uri, cache_dir or default_cache_dir(), telemetry) for i, uri in enumerate(plan.uris)]
    probes = {link.index: DroneProbe(link, plan) for link in links}
    try:
        deadline = time.monotonic() + plan.connect_timeout_s
        for link in links:
            link.open()
        for link in links:
            link.finished.wait(max(0.0, deadline - time.monotonic()))
        connected = [link for link in links if link.fully_connected.is_set()]
        wait_s = (plan.listen_s + plan.anchors.count * ANCHOR_EXTRA_WAIT_S + PINGS * PING_INTERVAL_S + MEMORY_WAIT_S
                  + CLOSE_MARGIN_S)
        stuck = run_on_links(connected, lambda link: probes[link.index].probe(), wait_s, "doctor")
        rows = []
        for link in links:
            probe = probes[link.index]
            if not link.fully_connected.is_set():
                reason = link.failure or f"no complete answer within {plan.connect_timeout_s:g} s"
                rows.append((link.uri, None, f"cannot connect ({reason}): check it is switched on, its battery "
                                             "charged and the URI (channel, address) right"))
            elif link in stuck or probe.failure:
                rows.append((link.uri, None, f"stopped answering while checked ({probe.failure or 'no answer'}): "
                                             "reboot it and run the doctor again"))
            else:
                rows.append((link.uri, probe.judge(budgets), None))
        return rows
    finally:
        close_all(links)


def render(rows: Sequence[tuple[str, list[Check] | None, str | None]], budgets: Sequence) -> tuple[str, bool]:
    """The table, the radio budgets and what to do; and whether every check of every drone passed."""
    header = ["drone", *CHECKS]
    lines, todo, passed = [], [], True
    table = []
    for index, (uri, checks, failure) in enumerate(rows):
        name = f"{index} {uri}"
        if checks is None:
            passed = False
            table.append([name, *(["-"] * len(CHECKS))])
            todo.append(f"drone {index} ({uri}): {failure}")
            continue
        table.append([name, *((("ok " if c.ok else "FAIL ") + c.cell) for c in checks)])
        for check_name, check in zip(CHECKS, checks):
            if not check.ok:
                passed = False
                todo.append(f"drone {index} ({uri}) {check_name}: {check.advice}")
    widths = [max(len(row[k]) for row in [header, *table]) for k in range(len(header))]
    for row in [header, *table]:
        lines.append("  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())
    for budget in budgets:
        lines.append(("radio ok: " if budget.fits else "radio OVER BUDGET: ") + budget.describe())
    if todo:
        lines.append("to do before flying:")
        lines.extend(f"  - {item}" for item in todo)
    else:
        lines.append("every check passed: ready to fly")
    return "\n".join(lines), passed


def add_parser(commands: argparse._SubParsersAction) -> None:
    doctor = commands.add_parser(
        "doctor", help="check every drone before a flight: firmware, deck, battery, link, anchors, estimator, params",
        description="Connect to every drone with cflib and print one row per drone, one column per check, and "
                    "what to do for each failure. Reads only (the TDoA engine's log selectors are put back).",
        epilog="Exit codes: 0 every check passed; 1 a check failed or a drone did not answer; 2 bad arguments.")
    doctor.add_argument("--uris", metavar="URI,URI,...", help="drones to check (default: the mission's agents' uri)")
    doctor.add_argument("--mission", metavar="NAME|FILE",
                        help="take the params file, anchors, battery limit and rate from a mission (default: source-seeking)")
    doctor.add_argument("--listen", type=float, default=4.0, metavar="S",
                        help="seconds of TDoA and estimator samples, shared out among the anchors (default 4)")
    doctor.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                        help="seconds to wait for every drone to connect (default 10)")
    doctor.set_defaults(func=command_doctor)


def plan_from_args(args: argparse.Namespace) -> DoctorPlan:
    """The drones and what they are checked against, refusing arguments nothing can use (MissionError, exit 2)."""
    mission = load_mission(args.mission or "source-seeking")
    if args.uris is not None:
        uris = [uri.strip() for uri in args.uris.split(",") if uri.strip()]
        if not uris:
            raise MissionError("--uris", None, "no URI given; write --uris radio://0/80/2M/E7E7E7E701,...")
    else:
        uris = [uri for uri in mission.uris if uri]
        if len(uris) != mission.n_agents:
            raise MissionError("--uris", None, f"the mission {mission.source} gives no uri for every agent; pass --uris")
    if len(set(uris)) != len(uris):
        raise MissionError("--uris", None, "duplicate URI: every drone needs its own")
    if any("://" not in uri for uri in uris):
        raise MissionError("--uris", None, f"{next(u for u in uris if '://' not in u)!r} is not a cflib URI "
                                           "(radio://, usb://, serial:// or udp://)")
    from cfswarm.radio_budget import parse_radio_uri

    for uri in uris:
        parse_radio_uri(uri)  # a radio URI cflib would misread is a ConfigError on --uris
    if not 0.5 <= args.listen <= 60:  # also refuses NaN
        raise MissionError("--listen", None, f"must be 0.5..60 seconds, got {args.listen}")
    if not 0 < args.connect_timeout <= 3600:
        raise MissionError("--connect-timeout", None, f"must be a number of seconds in (0, 3600], got {args.connect_timeout}")
    return DoctorPlan(tuple(uris), mission.safety.preflight_battery_v, dict(mission.params), mission.params_file,
                      mission.anchors, mission.rate_hz, mission.sim.radio_budget, float(args.listen),
                      float(args.connect_timeout))


def command_doctor(args: argparse.Namespace) -> int:
    from cfswarm.radio_budget import radio_budgets

    plan = plan_from_args(args)
    rows = examine(plan)
    text, passed = render(rows, radio_budgets(plan.uris, plan.rate_hz, emulated_radio=plan.emulated_radio))
    print(text)
    return 0 if passed else 1
