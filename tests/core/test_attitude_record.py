"""The true attitudes in flight records: written by the flights that have them, NaN for the others and for records
written before the columns existed, which still replay bit for bit."""

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

from cfswarm import cli
from cfswarm.record import ATTITUDE_COLUMNS, BATCH_KEYS, FOOTER_KEY, header_crc, read, read_checked
from cfswarm.replay import check_record
from flights import builtin_raw
from records import record_flight, short, stream_batches, write_stream

LEGACY = Path(__file__).resolve().parents[1] / "data" / "flights" / "legacy" / "before-integrity-checks.arrows"


def attitudes(table: pa.Table) -> np.ndarray:
    """(rows, 4) the record's true attitude quaternions, x y z w."""
    return np.column_stack([table.column(name).to_numpy() for name in ATTITUDE_COLUMNS])


@pytest.fixture(scope="module")
def unicycle_record(tmp_path_factory) -> Path:
    raw = short(builtin_raw("source-seeking"), 2.0)
    raw["sim"]["agent_model"] = "unicycle"
    return record_flight(tmp_path_factory.mktemp("unicycles"), raw)


def test_a_unicycle_flight_records_its_headings_as_unit_yaw_quaternions(unicycle_record):
    quaternions = attitudes(read(unicycle_record))
    assert np.isfinite(quaternions).all()
    assert np.allclose(np.linalg.norm(quaternions, axis=1), 1.0)
    assert np.array_equal(quaternions[:, :2], np.zeros((len(quaternions), 2)))  # a turn about z only
    assert np.ptp(quaternions[:, 2]) > 0.1  # the seeded headings differ, and the agents turn


def test_a_record_with_attitudes_replays_bit_for_bit(unicycle_record, capsys):
    assert cli.main(["replay", str(unicycle_record), "--check"]) == 0
    assert "identical bit for bit" in capsys.readouterr().out


def test_a_point_mass_flight_records_no_attitude(tmp_path):
    quaternions = attitudes(read(record_flight(tmp_path, short(builtin_raw("source-seeking"), 0.5))))
    assert quaternions.size and np.isnan(quaternions).all()


@pytest.fixture(scope="module")
def older_record(unicycle_record, tmp_path_factory) -> Path:
    """The unicycle record as a cfswarm without the attitude columns wrote it: its columns, checksums and footer."""
    schema, batches = stream_batches(unicycle_record)
    kept = [name for name in schema.names if name not in ATTITUDE_COLUMNS]
    older = pa.schema([schema.field(name) for name in kept], metadata=schema.metadata)
    rewritten = []
    for batch, custom in batches:
        custom = {k: v for k, v in custom.items() if k not in BATCH_KEYS}
        if FOOTER_KEY in custom:
            custom[FOOTER_KEY] = json.dumps({**json.loads(custom[FOOTER_KEY]), "header_crc32": header_crc(older)}, sort_keys=True)
        rewritten.append((pa.RecordBatch.from_arrays([batch.column(name) for name in kept], schema=older), custom))
    return write_stream(tmp_path_factory.mktemp("older") / "older.arrows", older, rewritten, resign=True)


def test_a_record_written_before_the_attitude_columns_reads_them_as_nan_and_stays_whole(older_record):
    table, integrity = read_checked(older_record)
    assert integrity.status == "verified", integrity.line()
    assert np.isnan(attitudes(table)).all() and len(attitudes(table)) == table.num_rows


def test_a_record_written_before_the_attitude_columns_replays_bit_for_bit(older_record, unicycle_record):
    ticks, difference = check_record(read(older_record), str(older_record))
    assert difference is None and ticks == check_record(read(unicycle_record), str(unicycle_record))[0] > 0


def test_a_record_from_before_the_integrity_checks_also_reads_nan_attitudes():
    table, integrity = read_checked(LEGACY)
    assert integrity.status == "unverifiable" and np.isnan(attitudes(table)).all()


def test_a_record_with_only_some_attitude_columns_is_refused_naming_the_missing_one(unicycle_record, tmp_path, capsys):
    table = read(unicycle_record).drop_columns(["true_qw"])
    path = tmp_path / "edited.arrows"
    with pa.OSFile(str(path), "wb") as sink, pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    assert cli.main(["replay", str(path), "--check"]) == 2
    assert "column true_qw: missing" in capsys.readouterr().err
