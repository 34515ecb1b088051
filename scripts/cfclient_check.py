"""The real cfclient, headless, against `cfswarm sim serve`: scan, connect, every param value read, the Loco tab's anchors.

cfclient is no cfswarm dependency: install it in a throwaway venv and name its python, e.g.
    python -m venv /tmp/cfclient-venv && /tmp/cfclient-venv/bin/pip install cfclient==2026.8.1
    python scripts/cfclient_check.py --cfclient-python /tmp/cfclient-venv/bin/python
This process serves one emulated drone on a free UDP port of 127.0.0.1 in cflib's scan range
(19850..19859), then runs this same file under cfclient's python (`--drive`), where Qt's offscreen
platform needs no X server. The driver picks the drone from cfclient's scanned interface list,
clicks Connect and polls cfclient's own tabs until every check passes or --timeout runs out; it
fetches no firmware list from the web and keeps its config and TOC cache in a temporary folder.
Prints a pass/fail table; exit 0 when all pass, 1 when one fails, 2 when it cannot run.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCAN_PORTS = range(19850, 19860)  # cflib's UDP driver scans these ports of 127.0.0.1
SERVE_START_S = 30.0
STOP_WAIT_S = 10.0
POLL_MS = 200


# ---------------------------------------------------------------- the driver, inside cfclient's python


def drive(uri: str, expected_path: Path, result_path: Path, timeout_s: float, screenshot_dir: Path | None) -> None:
    """Run cfclient's main window on the offscreen platform and write the checks' rows to result_path as JSON."""
    from PyQt6.QtCore import QTimer
    from PyQt6.QtWidgets import QApplication

    import cfclient.ui.dialogs.bootloader as bootloader

    bootloader.FirmwareDownloader.get_firmware_releases = lambda self: None  # no web request to the release API
    from cfclient.ui.main import MainUI, UIState

    expected = json.loads(expected_path.read_text())
    app = QApplication([sys.argv[0]])
    window = MainUI()
    window.show()
    tabs = window.loaded_tab_toolboxes
    params, loco, console, flight = tabs["Parameters"], tabs["Loco Positioning"], tabs["Console"], tabs["Flight Control"]
    for tab in (console, params, loco):  # a fresh config opens only the Flight tab; View > Tabs opens the others
        window._tab_toolbox_show_as_tab(tab)
    window.tab_widget.setCurrentWidget(flight)  # the Flight tab updates its thrust and motor bars only while shown
    started = time.monotonic()
    state = {"clicked": False, "rows": []}

    def interfaces() -> list[str]:
        combo = window.interfaceCombo
        return [combo.itemText(i) for i in range(combo.count())]

    def param_values() -> tuple[int, int]:
        leaves = [leaf for group in params._model._nodes for leaf in group.children]
        return sum(1 for leaf in leaves if not leaf.is_updating and leaf.value != ""), len(leaves)

    def anchors_shown() -> tuple[bool, str]:
        shown = {int(i): anchor for i, anchor in loco._anchors.items()}
        want = {int(i): position for i, position in expected["anchors"].items()}
        if sorted(shown) != sorted(want):
            return False, f"ids {sorted(shown)}, want {sorted(want)}"
        wrong = [i for i in want if not shown[i].is_active() or not shown[i].is_position_valid()
                 or max(abs(a - b) for a, b in zip(shown[i].get_position(), want[i])) > 1e-3]
        labels = loco._anchor_stats_container.count()
        if wrong or labels != len(want):
            first = shown[wrong[0]] if wrong else None
            seen = f"anchor {wrong[0]}: active {first.is_active()}, at {first.get_position()}" if first else ""
            return False, f"anchors {wrong} inactive or misplaced ({seen}), {labels} status labels"
        return True, f"{len(want)} anchors at their positions, {labels} status labels"

    def rows() -> list[tuple[str, bool, str]]:
        listed = uri in interfaces()
        connected = window.uiState == UIState.CONNECTED
        read, total = param_values()
        anchors_ok, anchors_detail = anchors_shown()
        text = console.console.toPlainText()
        thrust = flight.estimateThrust.text()
        quality = window.linkQualityBar.value()
        return [
            ("scan lists the drone", listed, uri if listed else f"interfaces: {interfaces()}"),
            ("connected", connected, f"ui state {window.uiState}"),
            ("Parameters: every value read", connected and total > 0 and read == total, f"{read}/{total} values"),
            ("Loco Positioning: deck found", bool(loco.is_loco_deck_active), "deck.bcLoco = 1 enabled the tab"),
            ("Loco Positioning: anchors shown", anchors_ok, anchors_detail),
            ("Console: firmware banner", expected["banner"] in text, f"{len(text)} characters"),
            ("Flight Control: thrust and motors", thrust != "", f"thrust {thrust!r}"),
            # cflib computes link quality from the Crazyradio's ack retries only; its UDP driver reports none.
            ("link quality bar (radio links only)", None, f"{quality} %"),
        ]

    shots = [("parameters", params), ("loco", loco), ("console", console), ("flight", flight)] if screenshot_dir else []

    def screenshot() -> None:  # one tab per timer tick, so Qt lays it out and paints it first
        name, tab = shots[0]
        if window.tab_widget.currentWidget() is not tab:
            window.tab_widget.setCurrentWidget(tab)
            return
        window.grab().save(str(screenshot_dir / f"cfclient-{name}.png"))
        shots.pop(0)

    def poll() -> None:
        if state["rows"] and (all(ok is not False for _, ok, _ in state["rows"]) or time.monotonic() - started > timeout_s):
            if shots:
                screenshot()
            else:
                app.quit()
            return
        if not state["clicked"] and uri in interfaces():
            window.interfaceCombo.setCurrentText(uri)
            window.connectButton.click()
            state["clicked"] = True
        state["rows"] = rows()

    timer = QTimer()
    timer.timeout.connect(poll)
    timer.start(POLL_MS)
    app.exec()
    timer.stop()
    result_path.write_text(json.dumps({"rows": state["rows"], "seconds": round(time.monotonic() - started, 1)}))
    window.cf.close_link()
    window.scanner.quit()
    window.scanner.wait(2000)
    os._exit(0)  # cfclient's input-device and ZMQ reader threads never end by themselves


# ---------------------------------------------------------------- the check, in cfswarm's python


def free_scan_port() -> int | None:
    """A port of cflib's UDP scan range that nothing on 127.0.0.1 holds now."""
    import socket

    for port in SCAN_PORTS:
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            probe.bind(("127.0.0.1", port))
            return port
        except OSError:
            continue
        finally:
            probe.close()
    return None


def own_session_with_ctrl_c() -> None:
    """In the server's child process: its own session, and SIGINT at its default even when this check inherited it ignored."""
    os.setsid()
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_server(port: int) -> subprocess.Popen:
    """`cfswarm sim serve --agents 1` on 127.0.0.1:port, returned once it prints that it serves."""
    server = subprocess.Popen(
        [sys.executable, "-c", "import sys; from cfswarm.cli import main; sys.exit(main())",
         "sim", "serve", "--agents", "1", "--base-port", str(port), "--host", "127.0.0.1"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, preexec_fn=own_session_with_ctrl_c,
    )
    deadline = time.monotonic() + SERVE_START_S
    while time.monotonic() < deadline:
        line = server.stdout.readline()
        if line.startswith("serving"):
            return server
        if not line and server.poll() is not None:
            break
    stop(server)
    raise RuntimeError(f"cfswarm sim serve did not start on port {port}")


def stop(process: subprocess.Popen) -> None:
    """SIGINT (the server's Ctrl-C), then SIGKILL if it does not end in time."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(STOP_WAIT_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def expected_screen() -> dict:
    """What the Loco and Console tabs should show for the served drone: the default arena's anchors, the banner's "is up and running" line."""
    from firmware_params import load_anchors
    from sim.crtp_services.console import FLASH_KB, banner
    from sim.crtp_services.platform import DEVICE_TYPE_NAME, FIRMWARE_VERSION

    anchors = load_anchors()
    first_line = banner(DEVICE_TYPE_NAME.decode(), FIRMWARE_VERSION.decode(), (0, 0, 0), FLASH_KB).splitlines()[1]
    return {"anchors": {str(int(i)): [float(c) for c in p] for i, p in zip(anchors.ids, anchors.positions)},
            "banner": first_line}


def check(cfclient_python: str, timeout_s: float, screenshot_dir: Path | None) -> int:
    """Serve, drive cfclient, print the table; the exit code."""
    try:
        probe = subprocess.run([cfclient_python, "-c", "import cfclient, PyQt6"], capture_output=True, text=True)
        usable = probe.returncode == 0
    except OSError:
        usable = False
    if not usable:
        print(f"error: --cfclient-python {cfclient_python} cannot import cfclient and PyQt6; "
              "install cfclient in a venv first (see this script's docstring)", file=sys.stderr)
        return 2
    port = free_scan_port()
    if port is None:
        print(f"error: every port {SCAN_PORTS.start}..{SCAN_PORTS.stop - 1} is in use; cfclient scans only those",
              file=sys.stderr)
        return 2
    uri = f"udp://127.0.0.1:{port}"
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="cfclient-check-") as scratch:
        scratch_dir = Path(scratch)
        (scratch_dir / "expected.json").write_text(json.dumps(expected_screen()))
        env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_CONFIG_HOME=str(scratch_dir / "config"),
                   SCAN_ADDRESS="127.0.0.1")
        server = start_server(port)
        try:
            command = [cfclient_python, str(Path(__file__).resolve()), "--drive", uri,
                       "--expected", str(scratch_dir / "expected.json"), "--result", str(scratch_dir / "result.json"),
                       "--timeout", str(timeout_s)]
            if screenshot_dir is not None:
                screenshot_dir.mkdir(parents=True, exist_ok=True)
                command += ["--screenshots", str(screenshot_dir.resolve())]
            driver = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                      start_new_session=True)
            try:
                output, _ = driver.communicate(timeout=timeout_s + 30.0)
            except subprocess.TimeoutExpired:
                os.killpg(driver.pid, signal.SIGKILL)
                output, _ = driver.communicate()
        finally:
            stop(server)
        result_file = scratch_dir / "result.json"
        if not result_file.exists():
            print(output[-4000:], file=sys.stderr)
            print("error: cfclient ended without a result (its output is above)", file=sys.stderr)
            return 1
        result = json.loads(result_file.read_text())
    width = max(len(name) for name, _, _ in result["rows"])
    print(f"cfclient against {uri}: {result['seconds']} s in cfclient, {time.monotonic() - started:.1f} s in all")
    for name, ok, detail in result["rows"]:
        print(f"  {'INFO' if ok is None else 'PASS' if ok else 'FAIL'}  {name:<{width}}  {detail}")
    passed = sum(1 for _, ok, _ in result["rows"] if ok is True)
    failed = sum(1 for _, ok, _ in result["rows"] if ok is False)
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cfclient-python", help="the python of a venv where cfclient is installed")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds cfclient gets to pass every check")
    parser.add_argument("--screenshots", type=Path, help="save PNGs of the Parameters, Loco, Console and Flight tabs here")
    parser.add_argument("--drive", metavar="URI", help=argparse.SUPPRESS)
    parser.add_argument("--expected", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--result", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.timeout <= 0:
        parser.error("--timeout must be positive")
    if args.drive:
        drive(args.drive, args.expected, args.result, args.timeout, args.screenshots)
        return 0
    if not args.cfclient_python:
        parser.error("--cfclient-python is required")
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    try:
        return check(args.cfclient_python, args.timeout, args.screenshots)
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
