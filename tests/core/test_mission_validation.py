"""Invalid mission files are rejected before anything connects: the key is named and the exit code is 2."""

import copy
import math
import tomllib

import pytest

from cfswarm.cli import main
from cfswarm.mission import BUILTIN_DIR, MissionError, builtin_missions, load_mission, parse_mission

BASE = tomllib.loads((BUILTIN_DIR / "source-seeking.toml").read_text())


def mutate(path: str, value):
    raw = copy.deepcopy(BASE)
    node = raw
    keys = path.split(".")
    for key in keys[:-1]:
        node = node[int(key)] if key.isdigit() else node[key]
    last = keys[-1]
    if value is DELETE:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return raw


DELETE = object()

CASES = [
    ("unknown key", "flocking.gamma", 1.0, "flocking.gamma"),
    ("unknown table", "extras", {}, "extras"),
    ("wrong type", "mission.duration_s", "sixty", "mission.duration_s"),
    ("bool for a number", "flocking.d", True, "flocking.d"),
    ("non-finite number", "flocking.c", math.nan, "flocking.c"),
    ("infinite number", "mission.rate_hz", math.inf, "mission.rate_hz"),
    ("r below d", "flocking.r", 0.5, "flocking.r"),
    ("unknown mission kind", "mission.kind", "orbit", "mission.kind"),
    ("start outside the arena", "agents.1.start", [5.0, 1.0], "agents[1].start"),
    ("start with a NaN", "agents.0.start", [math.nan, 1.0], "agents[0].start"),
    ("duplicate agent uri", "agents.2.uri", "radio://0/80/2M/E7E7E7E701", "agents[2].uri"),
    ("duplicate start position", "agents.2.start", [3.1, 2.0], "agents[2].start"),
    ("bad uri scheme", "agents.0.uri", "http://drone", "agents[0].uri"),
    ("too few agents for the estimator", "agents", [{"start": [1.0, 1.0]}, {"start": [2.0, 2.0]}], "agents"),
    ("bump parameter out of range", "flocking.h", 1.5, "flocking.h"),
    ("negative weights", "field.weights", [1.0, -2.0], "field.weights"),
    ("level mission without psi_ref", "mission.kind", "level_tracking", "mission.psi_ref"),
    ("takeoff above the ceiling", "mission.takeoff_height_m", 3.0, "mission.takeoff_height_m"),
    ("separation limit above the spacing", "safety.min_separation_m", 0.7, "safety.min_separation_m"),
    ("unknown agent model", "sim.agent_model", "blimp", "sim.agent_model"),
    ("fault for a missing agent", "sim.faults", {"drone_lost": [{"agent": 7, "t": 3.0}]}, "sim.faults.drone_lost[0].agent"),
    ("missing spacing", "flocking.d", DELETE, "flocking.d"),
]


@pytest.mark.parametrize("label,path,value,key", CASES, ids=[c[0] for c in CASES])
def test_invalid_mission_is_rejected_naming_the_key(label, path, value, key):
    with pytest.raises(MissionError) as error:
        parse_mission(mutate(path, value), "bad.toml", "bad", None)
    assert f"bad.toml: {key}" in str(error.value)


@pytest.mark.parametrize("label,path,value,key", CASES[:6], ids=[c[0] for c in CASES[:6]])
def test_cli_exits_2_and_names_the_key_for_an_invalid_mission_file(tmp_path, capsys, label, path, value, key):
    raw = mutate(path, value)
    text = toml_dump(raw)
    file = tmp_path / "bad.toml"
    file.write_text(text)
    assert main(["fly", "--sim", "--fast", "--mission", str(file), "--record", str(tmp_path / "r.arrows")]) == 2
    err = capsys.readouterr().err
    assert key in err and "nothing flew" in err
    assert not (tmp_path / "r.arrows").exists()


def test_toml_syntax_error_is_rejected_with_exit_code_2(tmp_path, capsys):
    file = tmp_path / "broken.toml"
    file.write_text("[mission\nkind = 'source_seeking'\n")
    assert main(["fly", "--sim", "--mission", str(file)]) == 2
    assert "not valid TOML" in capsys.readouterr().err


def test_unknown_builtin_mission_lists_the_builtin_ones(capsys):
    assert main(["fly", "--sim", "--mission", "no-such-mission"]) == 2
    assert "source-seeking" in capsys.readouterr().err


def test_every_builtin_mission_validates():
    for name in builtin_missions():
        assert load_mission(name).n_agents >= 1


def toml_dump(value, prefix=""):
    """A small TOML writer for the test's mutated missions (tables, arrays of tables, scalars, NaN/inf)."""
    def scalar(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v)))
        if isinstance(v, str):
            return '"' + v + '"'
        if isinstance(v, list):
            return "[" + ", ".join(scalar(x) for x in v) + "]"
        return str(v)

    lines, tables = [], []
    for key, v in value.items():
        if isinstance(v, dict):
            tables.append((key, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables.append((key, v))
        else:
            lines.append(f"{key} = {scalar(v)}")
    for key, v in tables:
        name = f"{prefix}{key}"
        if isinstance(v, dict):
            lines.append(f"[{name}]")
            lines.append(toml_dump(v, name + "."))
        else:
            for item in v:
                lines.append(f"[[{name}]]")
                lines.append(toml_dump(item, name + "."))
    return "\n".join(lines)
