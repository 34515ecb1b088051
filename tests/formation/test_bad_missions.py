"""Hostile and broken formation mission files: each is refused with an error naming the key, and nothing flies (exit 2)."""

from __future__ import annotations

from pathlib import Path

import pytest

from cfswarm.cli import main
from cfswarm.formation.mission_file import load_formation_mission
from cfswarm.mission import MissionError

HERE = Path(__file__).resolve().parent
BAD = sorted((HERE / "bad").glob("*.toml"))


def expected_key(path: Path) -> str:
    """The key a bad file's first line names: '# expect: leader.agent'."""
    first = path.read_text().splitlines()[0]
    assert first.startswith("# expect: "), f"{path.name} must start with '# expect: KEY'"
    return first[len("# expect: "):].strip()


def test_the_base_of_the_bad_files_is_a_valid_mission():
    mission = load_formation_mission(HERE / "good-three-agents.toml")
    assert mission.n_agents == 3 and mission.leader == 0


@pytest.mark.parametrize("path", BAD, ids=[path.stem for path in BAD])
def test_a_bad_formation_file_is_refused_naming_its_key(path):
    with pytest.raises(MissionError) as raised:
        load_formation_mission(path)
    assert f": {expected_key(path)}: " in str(raised.value), str(raised.value)


def test_fly_exits_2_on_a_bad_formation_file_and_writes_no_record(tmp_path, capsys):
    record = tmp_path / "never.arrows"
    code = main(["fly", "--sim", "--fast", "--mission", str(HERE / "bad" / "f-leader-listens.toml"),
                 "--record", str(record)])
    assert code == 2
    assert "formation.neighbours" in capsys.readouterr().err
    assert not record.exists()


def test_a_formation_mission_refuses_real_drones(tmp_path, capsys):
    code = main(["fly", "--uris", "radio://0/80/2M/E7E7E7E701", "--mission", "formation-leader-follower",
                 "--record", str(tmp_path / "r.arrows")])
    assert code == 2
    assert "--sim" in capsys.readouterr().err
