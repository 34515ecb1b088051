"""Records you can trust: a record's path never comes from a name in a file, no record is overwritten, every batch is
numbered and checksummed, the stream ends with a footer, and SIGTERM or Ctrl-C land the swarm with the record whole.

The corrupted records are built from one short real flight (the `flown` fixture), as a crash, a bad disk or an
editor would leave them; `replay --check` must fail each (exit 1, naming what and where) or refuse it (exit 2).
"""

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pytest

from cfswarm import cli
from cfswarm.campaign import mission_file
from cfswarm.landing_signals import LandingSignals, Terminated
from cfswarm.record import Recorder, read, read_checked
from flights import builtin_raw
from records import record_flight, rewrite_table, short, stream_batches, write_stream

LEGACY = Path(__file__).resolve().parents[1] / "data" / "flights" / "legacy" / "before-integrity-checks.arrows"
SHORT_MISSION = Path(__file__).resolve().parents[1] / "data" / "missions" / "short-source-seeking.toml"
FLIGHT_TIMEOUT_S = 120.0


@pytest.fixture(scope="module")
def flown(tmp_path_factory) -> Path:
    """One real 2 s flock flight, recorded: the source of every corrupted record below."""
    return record_flight(tmp_path_factory.mktemp("flown"), short(builtin_raw("source-seeking"), 2.0))


def replay_check(path: Path, capsys) -> tuple[int, str]:
    code = cli.main(["replay", str(path), "--check"])
    captured = capsys.readouterr()
    return code, captured.out + captured.err


def same_values(a: pa.Table, b: pa.Table) -> bool:
    """Every column holds the same values (NaN equal to NaN) and the metadata is the same."""
    if a.schema != b.schema or a.schema.metadata != b.schema.metadata or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x, y = a.column(name).to_numpy(zero_copy_only=False), b.column(name).to_numpy(zero_copy_only=False)
        if not (np.array_equal(x, y, equal_nan=True) if x.dtype.kind == "f" else list(x) == list(y)):
            return False
    return True


def flock_rows(table: pa.Table) -> np.ndarray:
    return np.flatnonzero(np.array(table.column("phase").to_pylist()) == "flock")


def test_a_whole_record_is_verified_and_its_footer_holds_ticks_agents_and_outcome(flown, capsys):
    table, integrity = read_checked(flown)
    footer = json.loads(table.schema.metadata[b"footer"])
    assert integrity.status == "verified"
    assert footer["ticks"] * footer["agents"] == table.num_rows and footer["agents"] == 3
    assert footer["outcome"] == "completed" and footer["t_end"] == table.column("t")[-1].as_py()
    code, out = replay_check(flown, capsys)
    assert code == 0 and "integrity: verified" in out and "identical bit for bit" in out


def test_a_record_written_before_integrity_checks_still_replays_flagged_unverifiable(capsys):
    code, out = replay_check(LEGACY, capsys)
    assert code == 0
    assert "unverifiable (written before integrity checks)" in out and "identical bit for bit" in out


def test_a_record_cut_by_a_crash_is_reported_truncated_at_its_last_whole_tick(flown, tmp_path, capsys):
    data = flown.read_bytes()
    cut = tmp_path / "cut.arrows"
    cut.write_bytes(data[: int(len(data) * 0.7)])
    t_end = read(cut).column("t")[-1].as_py()
    code, out = replay_check(cut, capsys)
    assert code == 1 and f"truncated at t = {t_end:.2f} s" in out
    code = cli.main(["replay", str(cut)])
    out = capsys.readouterr().out
    assert code == 1 and "integrity FAILED" in out and "agents" in out  # the summary of what is there, and a failure


def test_a_record_without_its_footer_is_truncated_not_passed(flown, tmp_path, capsys):
    schema, batches = stream_batches(flown)
    code, out = replay_check(write_stream(tmp_path / "no-footer.arrows", schema, batches[:-1]), capsys)
    assert code == 1 and "truncated at t = " in out and "without its footer" in out


def test_a_missing_batch_is_a_sequence_gap_named_by_batch_and_time(flown, tmp_path, capsys):
    schema, batches = stream_batches(flown)
    code, out = replay_check(write_stream(tmp_path / "gap.arrows", schema, batches[:3] + batches[4:]), capsys)
    assert code == 1 and "sequence gap at batch 3 (t = " in out and "numbered 4, expected 3" in out


@pytest.mark.parametrize("column", ["vx", "true_y", "min_separation", "psi", "agent", "valid", "event"])
def test_a_single_byte_flip_in_a_column_is_a_checksum_mismatch_naming_the_column(flown, tmp_path, capsys, column):
    table = read(flown)
    values = table.column(column).combine_chunks()
    buffers = values.buffers()
    data = bytearray(buffers[-1].to_pybytes() if buffers[-1] is not None else b"")
    data[len(data) // 2] ^= 0x10
    flipped = pa.Array.from_buffers(values.type, len(values), [*buffers[:-1], pa.py_buffer(bytes(data))])
    edited = table.set_column(table.schema.get_field_index(column), column, flipped)
    code, out = replay_check(rewrite_table(flown, tmp_path / "flipped.arrows", edited), capsys)
    assert code == 1 and f"checksum mismatch in column {column} of batch " in out


def test_flock_rows_relabelled_land_are_caught_by_the_checksum(flown, tmp_path, capsys):
    table = read(flown)
    phase = ["land" if value == "flock" else value for value in table.column("phase").to_pylist()]
    edited = table.set_column(table.schema.get_field_index("phase"), "phase", pa.array(phase))
    code, out = replay_check(rewrite_table(flown, tmp_path / "relabelled.arrows", edited), capsys)
    assert code == 1 and "checksum mismatch in column phase of batch 2" in out


def test_fewer_ticks_than_the_footer_says_fails_even_with_every_batch_signed_again(flown, tmp_path, capsys):
    table = read(flown)
    keep = np.ones(table.num_rows, dtype=bool)
    keep[flock_rows(table)[9:]] = False  # all but three flock ticks dropped
    edited = rewrite_table(flown, tmp_path / "dropped.arrows", table.filter(pa.array(keep)), resign=True)
    footer = json.loads(table.schema.metadata[b"footer"])
    code, out = replay_check(edited, capsys)
    assert code == 1 and f"the footer says {footer['ticks']} ticks of 3 agents, the record holds " in out


@pytest.mark.parametrize("batch, key, value, phrase", [
    (1, "seq", "\u00b2", "batch 1 (t = "), (1, "seq", "9" * 5000, "has no sequence number"),
    (1, "crc32", "zz", "has no checksum of every column"), (-1, "footer", "[]", "the footer is not a table"),
    (-1, "footer", '{"ticks": 1e400}', "the footer is not a table"), (-1, "footer", "{" * 100000, "not a table"),
], ids=["superscript-seq", "huge-seq", "bad-crc", "footer-list", "footer-overflow", "footer-nested"])
def test_edited_batch_metadata_is_named_not_a_traceback(flown, tmp_path, capsys, batch, key, value, phrase):
    schema, batches = stream_batches(flown)
    batches[batch] = (batches[batch][0], {**batches[batch][1], key: value})
    resign = key == "footer"  # the footer's own batch checksum made to match, so the footer itself is judged
    code, out = replay_check(write_stream(tmp_path / "edited.arrows", schema, batches, resign=resign), capsys)
    assert code == 1 and phrase in out


def test_nulls_written_into_a_record_are_a_checksum_mismatch(flown, tmp_path, capsys):
    table = read(flown)
    for name in ("valid", "t"):
        mask = np.zeros(table.num_rows, dtype=bool)
        mask[flock_rows(table)[4]] = True
        column = table.column(name).combine_chunks()
        nulled = pc.if_else(pa.array(mask), pa.scalar(None, column.type), column)
        table = table.set_column(table.schema.get_field_index(name), name, nulled)
    code, out = replay_check(rewrite_table(flown, tmp_path / "nulls.arrows", table), capsys)
    assert code == 1 and "checksum mismatch in column t of batch 2" in out


def test_an_edited_mission_is_a_header_mismatch(flown, tmp_path, capsys):
    schema, batches = stream_batches(flown)
    meta = dict(schema.metadata)
    meta[b"seed"] = b"2"
    code, out = replay_check(write_stream(tmp_path / "seed.arrows", schema.with_metadata(meta), batches), capsys)
    assert code == 1 and "the header (columns, mission, seed or version) differs" in out


@pytest.mark.parametrize("edit, phrase", [
    (lambda t: t.drop_columns(["vx"]), "column vx: missing"),
    (lambda t: t.append_column("extra", t.column("vx")), "column extra: not a column of a cfswarm flight record"),
    (lambda t: t.set_column(t.schema.get_field_index("psi"), "psi", t.column("psi").cast(pa.string())),
     "column psi: is string, expected double"),
], ids=["missing-column", "extra-column", "string-typed-column"])
def test_a_record_missing_a_column_or_with_one_of_the_wrong_type_is_refused(flown, tmp_path, capsys, edit, phrase):
    table = edit(read(flown))
    path = tmp_path / "edited.arrows"
    with pa.OSFile(str(path), "wb") as sink, pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    code, out = replay_check(path, capsys)
    assert code == 2 and phrase in out


def test_byte_flips_in_the_header_and_across_the_file_never_pass_an_altered_record(flown, tmp_path, capsys):
    data = flown.read_bytes()
    original = read(flown)
    offsets = list(range(100)) + list(np.linspace(100, len(data) - 1, 40).astype(int))
    for offset in offsets:
        flipped = bytearray(data)
        flipped[offset] ^= 0xFF
        path = tmp_path / "flipped.arrows"
        path.write_bytes(bytes(flipped))
        code, out = replay_check(path, capsys)  # a traceback fails the test here
        assert code in (0, 1, 2), f"byte {offset}: exit {code}"
        if code == 0:  # a flip in padding the reader never looks at: the record is what was written
            assert same_values(read(path), original), f"byte {offset}: an altered record passed"
        else:
            assert "FAILED" in out or "error:" in out


def test_a_mission_name_cannot_choose_where_the_record_goes(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "record_stamp", lambda: "20260101-000000")
    raw = short(builtin_raw("source-seeking"), 1.0)
    raw["mission"]["name"] = "../../" + "x" * 5000
    code = cli.main(["fly", "--sim", "--fast", "--mission", str(mission_file.write(tmp_path / "m.toml", raw)), "--quiet"])
    assert code in (0, 3), capsys.readouterr().err
    (record,) = (tmp_path / "flights").iterdir()
    assert record.name == "_.._" + "x" * (cli.RECORD_NAME_MAX - 4) + "-20260101-000000.arrows"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["flights", "m.toml"]


@pytest.mark.parametrize("name, stem", [
    ("/etc/passwd", "_etc_passwd"), ("../..", "_"), ("a\0b", "a_b"), ("a/b\\c", "a_b_c"), ("...", "flight"),
    ("", "flight"), ("x" * 5000, "x" * cli.RECORD_NAME_MAX), ("source-seeking", "source-seeking"),
])
def test_a_mission_name_becomes_a_plain_file_name(name, stem):
    assert cli.record_stem(name) == stem


def test_two_flights_on_one_default_path_get_two_records(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli, "record_stamp", lambda: "20260101-000000")
    fly = ["fly", "--sim", "--fast", "--agent-model", "point_mass", "--duration", "1", "--quiet"]
    assert cli.main(fly) in (0, 3) and cli.main(fly) in (0, 3)
    records = sorted(path.name for path in (tmp_path / "flights").iterdir())
    assert records == ["source-seeking-20260101-000000-2.arrows", "source-seeking-20260101-000000.arrows"]
    assert all(read_checked(tmp_path / "flights" / name)[1].status == "verified" for name in records)


def test_an_existing_record_is_never_overwritten_without_force(tmp_path, capsys):
    record = tmp_path / "taken.arrows"
    record.write_bytes(b"an earlier flight")
    fly = ["fly", "--sim", "--fast", "--agent-model", "point_mass", "--duration", "1", "--quiet", "--record", str(record)]
    assert cli.main(fly) == 2
    err = capsys.readouterr().err
    assert f"{record}: --record: exists" in err and "--force" in err and "nothing flew" in err
    assert record.read_bytes() == b"an earlier flight"
    with pytest.raises(FileExistsError):
        Recorder(record, short(builtin_raw("source-seeking")), 1)
    assert cli.main(fly + ["--force"]) in (0, 3)
    assert read_checked(record)[1].status == "verified"


@pytest.mark.parametrize("flag, target, phrase", [
    ("--record", "folder", "is a directory"),
    ("--record", "file/x.arrows", "'file' is not a directory"),
    ("--record", "missing/x.arrows", "does not exist"),
    ("--record", "/sys/cfswarm-test.arrows", "cannot be written"),
    ("--viz", "folder.rrd", "is a directory"),
    ("--viz", "/sys/cfswarm-test.rrd", "cannot be written"),
])
def test_fly_to_a_directory_or_an_unwritable_path_is_exit_2_and_nothing_flies(tmp_path, monkeypatch, capsys, flag,
                                                                            target, phrase):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder.rrd").mkdir()
    (tmp_path / "file").write_text("")
    argv = ["fly", "--sim", "--fast", "--agent-model", "point_mass", "--duration", "1", flag, target]
    if flag != "--record":
        argv += ["--record", str(tmp_path / "r.arrows")]
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    assert f"{flag}: " in captured.err and phrase in captured.err and "nothing flew" in captured.err
    assert "phase connect" not in captured.err and not (tmp_path / "r.arrows").exists()
    assert not (tmp_path / "flights").exists()


@pytest.mark.parametrize("argv, phrase", [
    (["replay", "folder"], "not a regular file"),
    (["replay", "RECORD", "--viz", "folder.rrd"], "--viz: is a directory"),
    (["replay", "RECORD", "--viz", "/sys/cfswarm-test.rrd"], "--viz: cannot be written"),
    (["replay", "a\0b.arrows"], "NUL"),
])
def test_replay_of_a_directory_or_to_an_unwritable_path_is_exit_2(flown, tmp_path, monkeypatch, capsys, argv, phrase):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder.rrd").mkdir()
    assert cli.main([str(flown) if arg == "RECORD" else arg for arg in argv]) == 2
    assert phrase in capsys.readouterr().err


def test_the_cli_lands_on_sigint_and_sigterm_whatever_it_inherited():
    previous = {signum: signal.signal(signum, signal.SIG_IGN) for signum in (signal.SIGINT, signal.SIGTERM)}
    try:
        with LandingSignals():
            with pytest.raises(Terminated):
                os.kill(os.getpid(), signal.SIGTERM)
            with pytest.raises(KeyboardInterrupt):
                os.kill(os.getpid(), signal.SIGINT)
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN and signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def wait_for_line(process: subprocess.Popen, text: str, timeout_s: float) -> None:
    """Read the child's stderr until a line contains text (the child stops by itself at the latest at its end)."""
    deadline = time.monotonic() + timeout_s
    for line in process.stderr:
        if text in line:
            return
        assert time.monotonic() < deadline, f"no line with {text!r} in {timeout_s} s"
    pytest.fail(f"the flight ended without a line with {text!r}")


def default_signals() -> None:
    """The child starts with SIGINT and SIGTERM at their defaults, whatever the test runner inherited."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def test_sigterm_mid_flight_lands_every_drone_and_leaves_a_whole_record(tmp_path):
    raw = tomllib.loads(SHORT_MISSION.read_text())
    raw["mission"].update(takeoff_duration_s=1.0, takeoff_hold_s=1.0, land_duration_s=1.0)
    raw["sim"]["agent_model"] = "point_mass"
    mission = mission_file.write(tmp_path / "short.toml", raw)
    record = tmp_path / "terminated.arrows"
    command = [sys.executable, "-m", "cfswarm.cli", "fly", "--sim", "--mission", str(mission), "--record", str(record)]
    flight = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              preexec_fn=default_signals)
    try:
        wait_for_line(flight, "] flock ", 60.0)  # the progress line 5 s into the 10 s flock
        flight.send_signal(signal.SIGTERM)
        out, err = flight.communicate(timeout=FLIGHT_TIMEOUT_S)
    finally:
        if flight.poll() is None:
            flight.kill()
            flight.communicate()
    assert flight.returncode == 143, err
    assert "SIGTERM" in out and "landed: 3/3" in out
    table, integrity = read_checked(record)
    assert integrity.status == "verified", integrity.line()
    footer = json.loads(table.schema.metadata[b"footer"])
    assert footer["outcome"].startswith("aborted: SIGTERM")
    phases = table.column("phase").to_pylist()
    assert phases[-1] == "done" and "land" in phases
    assert np.all(table.column("true_z").to_numpy()[-3:] < 0.05)


def test_the_abort_reason_of_a_signal_comes_from_its_type_even_when_a_codec_rewrote_its_message():
    """A SIGTERM that lands while numpy reads a cached .npz is raised inside zipfile's cp437 decoding, which prefixes
    its message ("decoding with 'cp437' codec failed (Terminated: ...)"): a formation record then said so."""
    import codecs

    from cfswarm.landing_signals import CTRL_C_REASON, SIGTERM_REASON, Terminated, interrupt_reason

    def decode(data, errors="strict"):
        raise Terminated(SIGTERM_REASON)

    def search(name):
        return codecs.CodecInfo(None, decode, name="cfswarm-interrupted") if name == "cfswarm_interrupted" else None

    codecs.register(search)
    try:
        with pytest.raises(Terminated) as caught:
            b"x".decode("cfswarm_interrupted")
    finally:
        codecs.unregister(search)
    assert str(caught.value) != SIGTERM_REASON  # the codec's words are in it
    assert interrupt_reason(caught.value) == SIGTERM_REASON
    assert interrupt_reason(KeyboardInterrupt()) == CTRL_C_REASON
