"""`cfswarm lps` against an emulated Loco Positioning node on a pseudo-terminal: the real client code (pyserial)
reads, configures and verifies; what a node cannot do or does not store is an error with nothing half-written."""

import os
import signal
import subprocess
import sys

import pytest

from cfswarm import cli
from cfswarm.lps_console import read_node
from firmware_params import DEFAULT_ANCHORS, load_anchors
from sim.lps_node import EmulatedLpsNode, NodeConfig, NodeConsole

WAIT_S = 5.0  # the longest a test waits on the emulator's events (it answers in milliseconds)
TDOA3, TWR_ANCHOR = 4, 0


@pytest.fixture
def serve():
    """Start emulated nodes; every one is stopped at the end of the test."""
    nodes = []

    def start(console: NodeConsole) -> EmulatedLpsNode:
        node = EmulatedLpsNode(console).start()
        nodes.append(node)
        return node

    yield start
    for node in nodes:
        node.stop()


def unplugged(node: EmulatedLpsNode) -> EmulatedLpsNode:
    """Wait until the emulator saw the client close the port (the node restarts with what it stored)."""
    assert node.disconnected.wait(WAIT_S)
    return node


def lps(*args: str) -> int:
    return cli.main(["lps", *args])


def test_list_shows_id_mode_firmware_and_stored_position(serve, capsys):
    node = serve(NodeConsole(NodeConfig(3, TDOA3, (1.5, -2.0, 0.15))))
    old = serve(NodeConsole(NodeConfig(7, TWR_ANCHOR), firmware="2017.05"))
    assert lps("list", "--port", node.path, "--port", old.path) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["PORT", "ID", "MODE", "FIRMWARE", "STORED", "POSITION"]
    assert out[1].split() == [node.path, "3", "TDoA", "Anchor", "V3", "2018.10", "or", "later", "1.5", "-2", "0.15"]
    assert out[2].split() == [old.path, "7", "TWR", "Anchor", "2017.05", "or", "earlier", "none"]


def test_configure_stores_id_and_mode_and_the_node_runs_them_after_a_restart(serve, capsys):
    console = NodeConsole(NodeConfig(0, TWR_ANCHOR))
    node = serve(console)
    assert lps("configure", "--port", node.path, "--id", "42", "--mode", "anchor", "--ranging", "tdoa3") == 0
    out = capsys.readouterr().out
    assert f"{node.path}: node 42, TDoA Anchor V3: wrote mode TDoA Anchor V3, id 42, read back" in out
    assert "restart it" in out
    assert console.stored == NodeConfig(42, TDOA3)
    state = read_node(unplugged(node).path)
    assert (state.node_id, state.running_mode) == (42, "TDoA Anchor V3")


@pytest.mark.parametrize("mode, ranging, index", [("tag", "twr", 1), ("sniffer", None, 2), ("anchor", "tdoa2", 3)])
def test_every_mode_maps_to_the_firmwares_own_index(serve, mode, ranging, index):
    console = NodeConsole(NodeConfig(1, TWR_ANCHOR))
    node = serve(console)
    args = ["configure", "--port", node.path, "--id", "1", "--mode", mode] + (["--ranging", ranging] if ranging else [])
    assert lps(*args) == 0
    assert console.stored.mode == index


def test_a_mode_the_firmware_lacks_is_refused_before_anything_is_written(serve, capsys):
    console = NodeConsole(NodeConfig(2, TWR_ANCHOR), firmware="2018.01")
    node = serve(console)
    assert lps("configure", "--port", node.path, "--id", "5", "--mode", "anchor", "--ranging", "tdoa3") == 1
    err = capsys.readouterr().err
    assert "its firmware (2018.01) has no 'TDoA Anchor V3' mode" in err and "lps-tools" in err
    assert console.stored == NodeConfig(2, TWR_ANCHOR)


def test_the_oldest_console_sets_ids_0_to_9_with_one_key_and_refuses_more(serve, capsys):
    console = NodeConsole(NodeConfig(2, TWR_ANCHOR), firmware="2017.05")
    node = serve(console)
    assert lps("configure", "--port", node.path, "--id", "7", "--mode", "tag", "--ranging", "twr") == 0
    assert console.stored == NodeConfig(7, 1)
    unplugged(node)
    assert lps("configure", "--port", node.path, "--id", "12", "--mode", "anchor", "--ranging", "twr") == 1
    assert "sets ids 0-9 only" in capsys.readouterr().err
    assert console.stored == NodeConfig(7, 1)


@pytest.mark.parametrize("fault, phrase", [
    ("silent", "no answer to 'h' and 'm' (help and the mode list) within 0.3 s"),
    ("garbage", "which lps-node-firmware never prints"),
    ("no-store", "the node reads back 'TWR Anchor': its EEPROM did not take it"),
])
def test_a_node_that_does_not_answer_answers_noise_or_stores_nothing_fails_with_exit_1(serve, capsys, fault, phrase):
    node = serve(NodeConsole(NodeConfig(0, TWR_ANCHOR), fault=fault))
    code = lps("configure", "--port", node.path, "--id", "3", "--mode", "anchor", "--ranging", "tdoa3",
               "--timeout", "0.3")
    assert code == 1
    assert phrase in capsys.readouterr().err


class IdRefusingConsole(NodeConsole):
    """A node whose EEPROM takes a mode but loses the id (cfgReadU8 finds no address)."""

    def _change_address(self, address, out):
        out.append(f"Updating address to 0x{address:02X}\r\nDevice address: Not found!\r\n")


def test_an_id_that_does_not_stick_puts_the_mode_back(serve, capsys):
    console = IdRefusingConsole(NodeConfig(4, TWR_ANCHOR))
    node = serve(console)
    assert lps("configure", "--port", node.path, "--id", "9", "--mode", "anchor", "--ranging", "tdoa3") == 1
    err = capsys.readouterr().err
    assert "the node reads back Not found!" in err and "its mode was put back to 'TWR Anchor', nothing changed" in err
    assert console.stored == NodeConfig(4, TWR_ANCHOR)


def test_a_position_is_checked_against_the_node_but_never_half_written(serve, capsys):
    console = NodeConsole(NodeConfig(1, TDOA3, (1.0, 2.0, 0.15)))
    node = serve(console)
    args = ["configure", "--port", node.path, "--id", "1", "--mode", "anchor", "--ranging", "tdoa3", "--position"]
    assert lps(*args, "1", "2", "0.15") == 0
    assert "position (1 2 0.15) already stored" in capsys.readouterr().out
    unplugged(node)
    assert lps("configure", "--port", node.path, "--id", "6", "--mode", "anchor", "--ranging", "tdoa2",
               "--position", "4", "3", "2.45") == 1
    err = capsys.readouterr().err
    assert "nothing written: position not stored by USB (stored: 1 2 0.15)" in err and "handleMenuMain" in err
    assert console.stored == NodeConfig(1, TDOA3, (1.0, 2.0, 0.15))


class ScriptedUser:
    """stdin for the anchor walk: for each answer, the user unplugs the last node and plugs in the next."""

    def __init__(self, node: EmulatedLpsNode, answers: list[str]):
        self.node, self.answers, self.consoles = node, list(answers), []

    def readline(self) -> str:
        if not self.answers:
            return ""
        unplugged(self.node)
        console = NodeConsole(NodeConfig(0, TWR_ANCHOR))
        self.consoles.append(console)
        self.node.replug(console)
        return self.answers.pop(0)


def test_the_anchor_walk_configures_each_node_of_the_file_in_turn(serve, capsys, monkeypatch):
    layout = load_anchors(DEFAULT_ANCHORS)
    node = serve(NodeConsole(NodeConfig()))
    user = ScriptedUser(node, ["\n"] * layout.count)
    monkeypatch.setattr(sys, "stdin", user)
    assert lps("configure", "--anchors", str(DEFAULT_ANCHORS), "--port", node.path) == 0
    out = capsys.readouterr().out
    assert [console.stored for console in user.consoles] == [NodeConfig(int(i), TDOA3) for i in sorted(layout.ids)]
    assert "anchor 0 at (0, 0, 0.15) m: plug in its node" in out
    assert "position not stored by USB (stored: none)" in out and "`cfswarm fly` sends (0 0 0.15)" in out
    assert "configured: 0, 1, 2, 3, 4, 5, 6, 7" in out and "not configured" not in out


def test_the_anchor_walk_reports_skipped_and_unfinished_anchors_with_exit_1(serve, capsys, monkeypatch):
    node = serve(NodeConsole(NodeConfig()))
    monkeypatch.setattr(sys, "stdin", ScriptedUser(node, ["\n", "s\n", "\n"]))
    assert lps("configure", "--anchors", str(DEFAULT_ANCHORS), "--port", node.path) == 1
    out = capsys.readouterr().out
    assert "stdin closed" in out
    assert "configured: 0, 2; not configured: 1, 3, 4, 5, 6, 7 (skipped: 1)" in out


class ScriptedLines:
    """stdin that answers from a list, then reports end of file."""

    def __init__(self, lines):
        self.lines = list(lines)

    def readline(self):
        return self.lines.pop(0) if self.lines else ""


def test_the_anchor_walk_asks_again_when_the_node_is_not_plugged_in_yet(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(sys, "stdin", ScriptedLines(["\n", "q\n"]))
    assert lps("configure", "--anchors", str(DEFAULT_ANCHORS), "--port", str(tmp_path / "ttyACM0")) == 1
    out = capsys.readouterr().out
    assert "not configured: --port: " in out and "fix it and press Enter to try again" in out
    assert out.count("anchor 0 at") == 2 and "configured: none" in out


@pytest.mark.parametrize("args, phrase", [
    (["--port", "/nonexistent/ttyACM0", "--id", "1", "--mode", "anchor", "--ranging", "twr"],
     "--port: /nonexistent/ttyACM0: No such file or directory"),
    (["--port", "/", "--id", "1", "--mode", "anchor", "--ranging", "twr"], "--port: / is not a serial port"),
    (["--port", "/dev/null", "--id", "256", "--mode", "anchor", "--ranging", "twr"], "--id: must be 0..255, got 256"),
    (["--port", "/dev/null", "--id", "1", "--mode", "tag", "--ranging", "tdoa2"], "a node is a tag only in TWR"),
    (["--port", "/dev/null", "--id", "1", "--mode", "sniffer", "--ranging", "tdoa3"], "a sniffer listens to every"),
    (["--port", "/dev/null", "--id", "1", "--mode", "anchor"], "--ranging: an anchor needs --ranging"),
    (["--port", "/dev/null", "--id", "1", "--mode", "anchor", "--ranging", "twr", "--position", "1", "nan", "0"],
     "--position: must be three finite coordinates"),
    (["--port", "/dev/null", "--id", "1", "--mode", "anchor", "--ranging", "twr", "--timeout", "0"], "--timeout"),
    (["--anchors", "a.yaml", "--id", "3"], "--anchors: takes ids, mode and positions from the file"),
])
def test_bad_arguments_exit_2_naming_the_option(args, phrase, capsys):
    assert lps("configure", *args) == 2
    assert phrase in capsys.readouterr().err


def interruptible() -> None:
    """In the child before exec: SIGINT as a terminal starts it, even if this test run was started ignoring it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sim_lps_node_serves_a_node_on_a_pty_until_ctrl_c():
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    server = subprocess.Popen([sys.executable, "-m", "cfswarm.cli", "sim", "lps-node", "--id", "11", "--mode", "3"],
                              stdout=subprocess.PIPE, text=True, env=env, preexec_fn=interruptible)
    try:
        first = server.stdout.readline()
        path = first.split(" on ")[1].strip()
        assert first.startswith("emulated LPS node (console 2018.10) on /dev/")
        state = read_node(path)
        assert (state.node_id, state.running_mode) == (11, "TDoA Anchor V2")
    finally:
        server.send_signal(signal.SIGINT)
        assert server.wait(WAIT_S) == 0
        server.stdout.close()
