"""The bad-input corpus (tests/data/bad/): every malformed mission, param and anchor file is refused before anything connects.

Each corpus file's first line says what the refusal must name, `# expect: KEY | PHRASE`: the error must read
`<file>: KEY: ...PHRASE...`. Missions (m-*.toml) are flown as they are; param files (p-*.yaml) and anchor files
(a-*.yaml) are flown through a copy of harness/valid.toml whose [firmware] table names them.
"""

import re
from pathlib import Path

import pytest

from cfswarm import cli
from cfswarm.mission import load_mission

BAD_DIR = Path(__file__).resolve().parents[1] / "data" / "bad"
HARNESS = BAD_DIR / "harness" / "valid.toml"
EXPECT = re.compile(r"^# expect: (?P<key>[^|]*[^| ]) \| (?P<phrase>\S.*)$")
FIRMWARE_KEY = {"p-": "params", "a-": "anchors"}


def corpus() -> list[Path]:
    """Every bad file in the corpus (the harness directory holds the valid mission, not bad files)."""
    return sorted(path for path in BAD_DIR.iterdir() if path.is_file())


def expectation(path: Path) -> tuple[str, str]:
    """(key, phrase) from the file's first line."""
    match = EXPECT.match(path.read_text().splitlines()[0])
    assert match, f"{path.name} must start with '# expect: KEY | PHRASE'"
    return match["key"], match["phrase"]


def mission_for(path: Path, tmp_path: Path) -> Path:
    """The mission file that exercises `path`: itself, or the harness mission pointing [firmware] at it."""
    if path.suffix == ".toml":
        return path
    mission = tmp_path / f"with-{path.stem}.toml"
    mission.write_text(HARNESS.read_text() + f'\n[firmware]\n{FIRMWARE_KEY[path.name[:2]]} = "{path.as_posix()}"\n')
    return mission


def test_corpus_has_at_least_forty_files_with_the_required_spread():
    names = [path.name for path in corpus()]
    missions = [n for n in names if n.startswith("m-") and n.endswith(".toml")]
    params = [n for n in names if n.startswith("p-") and n.endswith(".yaml")]
    anchors = [n for n in names if n.startswith("a-") and n.endswith(".yaml")]
    assert len(names) >= 40
    assert len(missions) >= 22 and len(params) >= 9 and len(anchors) >= 9
    assert sorted(missions + params + anchors) == sorted(names), "corpus files are m-*.toml, p-*.yaml or a-*.yaml"


@pytest.mark.parametrize("path", corpus(), ids=lambda path: path.name)
def test_every_corpus_file_states_its_expectation_on_its_first_line(path):
    key, phrase = expectation(path)
    assert key and phrase


def test_harness_mission_is_valid_so_each_refusal_comes_from_the_bad_file():
    assert load_mission(HARNESS).n_agents == 3


@pytest.mark.parametrize("path", corpus(), ids=lambda path: path.name)
def test_bad_file_is_refused_with_exit_code_2_naming_file_and_key_before_anything_connects(
        path, tmp_path, capsys, monkeypatch):
    key, phrase = expectation(path)
    opened = []
    monkeypatch.setattr(cli, "_open_transport", lambda *args: opened.append(args))
    record = tmp_path / "flight.arrows"
    mission = mission_for(path, tmp_path)

    code = cli.main(["fly", "--sim", "--fast", "--mission", str(mission), "--record", str(record)])

    err = capsys.readouterr().err
    assert code == 2, err
    assert f"{path}: {key}: " in err
    assert phrase.lower() in err.lower()
    assert "nothing flew" in err
    assert not opened and not record.exists()
