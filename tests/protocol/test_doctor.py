"""cfswarm doctor against emulated drones: every column passes on a healthy drone and fails under the [sim.faults]
key that presents its failure, with the exit code and the advice under the table."""

from __future__ import annotations

from pathlib import Path

import pytest

from cfswarm.cli import main
from cfswarm.mission import load_mission
from sim.loopback import free_base_port, served

MISSION = Path(__file__).resolve().parents[2] / "cfswarm" / "missions" / "source-seeking.toml"
# The boot values of the emulated drone for the params it models: a file of them matches a fresh drone.
MATCHING_PARAMS = """type: persistent_param_state
version: '1'
params:
  stabilizer.estimator: {is_stored: true, default_value: 2, stored_value: 2}
  stabilizer.controller: {is_stored: true, default_value: 1, stored_value: 1}
"""
URI = "udp://127.0.0.1:19880"  # of the argument checks, which exit before connecting


def _mission(tmp_path: Path, faults: str = "", agents: int = 1) -> Path:
    """source-seeking with `agents` drones, the matching param file and these [sim.faults] lines."""
    (tmp_path / "params.yaml").write_text(MATCHING_PARAMS)
    text = MISSION.read_text()
    head, _, rest = text.partition("[[agents]]")
    starts = ["[[agents]]" + block for block in rest.split("[[agents]]")][:agents]
    head = head.replace('gradient = "estimated"', 'gradient = "true"', 1)  # one or two drones estimate no gradient
    body = head + "".join(starts) + '\n[firmware]\nparams = "params.yaml"\n'
    if faults:
        body += "\n[sim.faults]\n" + faults + "\n"
    path = tmp_path / "mission.toml"
    path.write_text(body)
    return path


def _doctor(tmp_path: Path, capsys, faults: str = "", agents: int = 1) -> tuple[int, list[str], str]:
    """Serve the mission's drones, run cfswarm doctor on them; (exit code, table rows, whole output)."""
    path = _mission(tmp_path, faults, agents)
    mission = load_mission(path)
    with served(mission.n_agents, mission.starts, mission.sim, mission.anchors) as server:
        code = main(["doctor", "--uris", ",".join(server.uris), "--mission", str(path), "--listen", "1.2",
                     "--connect-timeout", "10"])
    out = capsys.readouterr().out
    return code, [line for line in out.splitlines() if line.startswith(("0 udp", "1 udp"))], out


def _cell(row: str, column: str, header: str) -> str:
    start = header.index(column)
    following = [header.index(c) for c in header.split() if header.index(c) > start]
    return row[start:min(following) if following else None].strip()


def _header(out: str) -> str:
    return next(line for line in out.splitlines() if line.startswith("drone"))


def test_healthy_drones_pass_every_check_and_exit_0(tmp_path, capsys):
    code, rows, out = _doctor(tmp_path, capsys, agents=2)
    assert code == 0, out
    assert len(rows) == 2
    assert "FAIL" not in out and "every check passed" in out
    header = _header(out)
    assert _cell(rows[0], "firmware", header).startswith("ok 2026.08 (proto 12)")
    assert _cell(rows[0], "anchors", header).startswith("ok 8/8 heard")


@pytest.mark.parametrize(("faults", "column", "advice"), [
    ('firmware_version = "2025.12.1"', "firmware", "older than 2026.04"),
    ("loco_deck = false", "Loco deck", "no Loco deck detected"),
    ("battery_start_v = 3.55", "battery", "below safety.preflight_battery_v"),
    ("anchors_silent = [5]", "anchors", "anchor 5 is not heard"),
    ("lps_outlier_rate = 0.6", "anchors", "are outliers"),
    ("lps_outages = [[0.0, 600.0]]", "estimator", "has not converged"),
    ('param_values = {"stabilizer.controller" = 2}', "params", "stabilizer.controller = 2, file 1"),
])
def test_each_fault_fails_its_column_with_what_to_do(tmp_path, capsys, faults, column, advice):
    code, rows, out = _doctor(tmp_path, capsys, faults)
    assert code == 1, out
    assert _cell(rows[0], column, _header(out)).startswith("FAIL"), out
    assert f"{column}: " in out and advice in out, out


def test_an_over_budget_radio_fails_the_radio_column(tmp_path, capsys):
    path = _mission(tmp_path, agents=2)
    text = path.read_text().replace("[sim]\n", "[sim]\nradio_budget = true\n").replace("rate_hz = 50.0", "rate_hz = 500.0")
    path.write_text(text)
    mission = load_mission(path)
    assert mission.sim.radio_budget and mission.rate_hz == 500, "two drones at 500 Hz on one emulated Crazyradio"
    with served(2, mission.starts, mission.sim, mission.anchors) as server:
        code = main(["doctor", "--uris", ",".join(server.uris), "--mission", str(path), "--listen", "1.2"])
    out = capsys.readouterr().out
    assert code == 1
    assert "radio OVER BUDGET" in out and "radio: over the radio budget" in out


@pytest.mark.parametrize(("argv", "message"), [
    (["--uris", f"{URI},{URI}"], "duplicate URI"),
    (["--uris", "radio://0/200/2M"], "channel"),
    (["--uris", URI, "--listen", "nan"], "--listen"),
    (["--uris", "localhost"], "not a cflib URI"),
    (["--mission", "no-such-mission.toml", "--uris", URI], "no-such-mission"),
])
def test_bad_arguments_exit_2_before_connecting(capsys, argv, message):
    assert main(["doctor", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_a_drone_that_does_not_answer_is_its_rows_failure(capsys):
    uri = f"udp://127.0.0.1:{free_base_port(1)}"  # nothing listens there
    code = main(["doctor", "--uris", uri, "--listen", "0.5", "--connect-timeout", "2"])
    out = capsys.readouterr().out
    assert code == 1
    assert "cannot connect" in out
