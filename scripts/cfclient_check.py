"""The real cfclient, headless, against cfswarm's emulated Crazyflie: scan, connect, every param value read, the Loco tab's anchors.

cfclient is no cfswarm dependency: install it in a throwaway venv and name its python, e.g.
    python -m venv /tmp/cfclient-venv && /tmp/cfclient-venv/bin/pip install cfclient==2026.8.1
    python scripts/cfclient_check.py --cfclient-python /tmp/cfclient-venv/bin/python
This process serves one emulated drone (the server `cfswarm sim serve` runs) on the first free UDP
port of 127.0.0.1 in cflib's scan range (19850..19859), then runs this same file under cfclient's
python (`--drive`), where Qt's offscreen platform needs no X server. The driver waits on cfclient's
own signals: the scan's end, then Connect clicked on the scanned drone, then each update of the
Parameters, Loco, Console and Flight tabs, until every check passes or --timeout runs out. It
fetches no firmware list from the web and keeps cfclient's config and TOC cache in a temporary
folder. Prints a pass/fail table; exit 0 when all pass, 1 when one fails, 2 when it cannot run.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

SCAN_PORTS = range(19850, 19860)  # cflib's UDP driver scans these ports of 127.0.0.1
DRIVER_START_S = 60.0  # on top of --timeout: cfclient's python importing Qt, numpy, scipy and vispy on a loaded machine
OUTPUT_TAIL = 4000  # characters of cfclient's output shown when it ends without a result


# ---------------------------------------------------------------- the driver, inside cfclient's python


def serialize_anchor_polling() -> None:
    """Make cfclient's Loco-tab poll and cflib's LOCO2 replies take turns, as a radio link's round trip makes them.

    cfclient 2026.8.1's AnchorStateMachine.poll sends a memory read and only then marks itself
    waiting; the reply's callback clears the mark from cflib's receive thread. cflib's UDP driver
    sends from the polling thread, releasing the GIL, and the emulator answers within 2 ms, so on a
    busy machine the reply lands first: the mark stays set and the tab never polls again (its
    anchors stay at the origin; 2 runs in 10 with the other core busy). One lock around both
    lets the reply be handled only after the poll has returned.
    """
    from cflib.crazyflie.mem.loco_memory_2 import LocoMemory2
    from cfclient.ui.tabs.locopositioning_tab import AnchorStateMachine

    turn = threading.Lock()
    poll, new_data = AnchorStateMachine.poll, LocoMemory2.new_data

    def locked_poll(self: AnchorStateMachine) -> None:
        with turn:
            poll(self)

    def locked_new_data(self: LocoMemory2, mem: object, addr: int, data: bytes) -> None:
        with turn:
            new_data(self, mem, addr, data)

    AnchorStateMachine.poll = locked_poll
    LocoMemory2.new_data = locked_new_data


def drive(uri: str, expected_path: Path, result_path: Path, timeout_s: float, screenshot_dir: Path | None) -> None:
    """Run cfclient's main window on the offscreen platform and write the checks' rows to result_path as JSON."""
    from PyQt6.QtCore import QTimer
    from PyQt6.QtWidgets import QApplication

    import cfclient.ui.dialogs.bootloader as bootloader

    bootloader.FirmwareDownloader.get_firmware_releases = lambda self: None  # no web request to the release API
    serialize_anchor_polling()
    from cfclient.ui.connectivity_manager import ConnectivityManager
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
    state: dict = {"scanned": False, "rows": [], "pending": False, "done": False}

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

    def rows() -> list[tuple[str, bool | None, str]]:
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

    def finish() -> None:
        """Freeze the rows, save the screenshots asked for, and leave the event loop (a modal error box's too)."""
        if state["done"]:
            return
        state["done"] = True
        state["rows"] = rows()
        if screenshot_dir is not None:
            for name, tab in (("parameters", params), ("loco", loco), ("console", console), ("flight", flight)):
                window.tab_widget.setCurrentWidget(tab)
                app.processEvents()  # lay the tab out and paint it before grabbing
                window.grab().save(str(screenshot_dir / f"cfclient-{name}.png"))
        app.quit()

    def evaluate() -> None:
        state["pending"] = False
        if state["done"]:
            return
        current = rows()
        state["rows"] = current
        if all(ok is not False for _, ok, _ in current):
            finish()

    def changed(*_: object) -> None:
        """Any update a check reads: evaluate once cfclient's own slots for it have run (coalesced)."""
        if not state["pending"]:
            state["pending"] = True
            QTimer.singleShot(0, evaluate)

    def connection_state(ui_state: int) -> None:
        if ui_state == ConnectivityManager.UIState.DISCONNECTED and not state["scanned"]:
            state["scanned"] = True  # cfclient's first scan has ended: its result is in the combo box
            if uri not in interfaces():
                finish()
                return
            window.interfaceCombo.setCurrentText(uri)
            window.connectButton.click()
        elif ui_state == ConnectivityManager.UIState.DISCONNECTED:
            finish()  # the link failed or was lost: nothing more will arrive
        changed()

    window._connectivity_manager.connection_state_changed.connect(connection_state)
    for signal_ in (params._model.proxy.dataChanged, params._model.layoutChanged,
                    loco._cb_param_to_detect_loco_deck_signal, loco._anchor_active_id_list_updated_signal,
                    loco._anchor_data_updated_signal, console.console.textChanged, flight._log_data_signal):
        signal_.connect(changed)
    QTimer.singleShot(int(timeout_s * 1000), finish)
    app.exec()
    result_path.write_text(json.dumps({"rows": state["rows"], "seconds": round(time.monotonic() - started, 1)}))
    window.cf.close_link()
    window.scanner.quit()
    window.scanner.wait(2000)
    os._exit(0)  # cfclient's input-device and ZMQ reader threads never end by themselves


# ---------------------------------------------------------------- the check, in cfswarm's python


def start_server():
    """One emulated drone serving on the first port of cflib's scan range that binds; None when every one is taken."""
    from sim.serve import ServeError, serve

    for port in SCAN_PORTS:
        server = serve(1, port)
        try:
            return server.start()
        except ServeError:
            server.stop()
    return None


def expected_screen() -> dict:
    """What the Loco and Console tabs should show for the served drone: the default arena's anchors, the banner's "is up and running" line."""
    from firmware_params import load_anchors
    from sim.crtp_services.console import FLASH_KB, banner
    from sim.crtp_services.platform import DEVICE_TYPE_NAME, FIRMWARE_VERSION

    anchors = load_anchors()
    first_line = banner(DEVICE_TYPE_NAME.decode(), FIRMWARE_VERSION.decode(), (0, 0, 0), FLASH_KB).splitlines()[1]
    return {"anchors": {str(int(i)): [float(c) for c in p] for i, p in zip(anchors.ids, anchors.positions)},
            "banner": first_line}


def run_driver(command: list[str], env: dict[str, str], timeout_s: float) -> str:
    """cfclient's python running the driver, in a session of its own; killed with its threads if it overruns; its output."""
    driver = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              start_new_session=True)
    try:
        return driver.communicate(timeout=timeout_s)[0]
    except subprocess.TimeoutExpired:
        os.killpg(driver.pid, signal.SIGKILL)
        return driver.communicate()[0]
    finally:
        if driver.poll() is None:  # interrupted (Ctrl-C): cfclient goes too
            os.killpg(driver.pid, signal.SIGKILL)
            driver.wait()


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
    started = time.monotonic()
    server = start_server()
    if server is None:
        print(f"error: every UDP port {SCAN_PORTS.start}..{SCAN_PORTS.stop - 1} of 127.0.0.1 is in use; "
              "cfclient scans only those", file=sys.stderr)
        return 2
    uri = server.uris[0]
    with server, tempfile.TemporaryDirectory(prefix="cfclient-check-") as scratch:
        scratch_dir = Path(scratch)
        (scratch_dir / "expected.json").write_text(json.dumps(expected_screen()))
        env = dict(os.environ, QT_QPA_PLATFORM="offscreen", XDG_CONFIG_HOME=str(scratch_dir / "config"),
                   SCAN_ADDRESS="127.0.0.1")
        command = [cfclient_python, str(Path(__file__).resolve()), "--drive", uri,
                   "--expected", str(scratch_dir / "expected.json"), "--result", str(scratch_dir / "result.json"),
                   "--timeout", str(timeout_s)]
        if screenshot_dir is not None:
            screenshot_dir.mkdir(parents=True, exist_ok=True)
            command += ["--screenshots", str(screenshot_dir.resolve())]
        output = run_driver(command, env, timeout_s + DRIVER_START_S)
        result_file = scratch_dir / "result.json"
        if not result_file.exists():
            print(output[-OUTPUT_TAIL:], file=sys.stderr)
            print("error: cfclient ended without a result (its output is above)", file=sys.stderr)
            return 1
        result = json.loads(result_file.read_text())
    width = max(len(name) for name, _, _ in result["rows"])
    print(f"cfclient against {uri}: {result['seconds']} s in cfclient, {time.monotonic() - started:.1f} s in all")
    for name, ok, detail in result["rows"]:
        print(f"  {'INFO' if ok is None else 'PASS' if ok else 'FAIL'}  {name:<{width}}  {detail}")
    passed = sum(1 for _, ok, _ in result["rows"] if ok is True)
    failed = [name for name, ok, _ in result["rows"] if ok is False]
    print(f"{passed} passed, {len(failed)} failed" + (f": {', '.join(failed)}" if failed else ""))
    return 0 if not failed else 1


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
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
