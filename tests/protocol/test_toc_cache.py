"""cfswarm's TOC cache: plain data checked on read; a bad file is one warning and a fresh download, never code run."""

from __future__ import annotations

import json
import logging
import os

import pytest
from cflib.crazyflie.log import LogTocElement
from cflib.crazyflie.param import ParamTocElement
from cflib.crazyflie.toccache import TocCache as CflibTocCache

from cfswarm.cflib_backend.toc_cache import MAX_FILE_BYTES, TocCache
from cfswarm.cflib_backend.transport import CflibTransport

from cflib_harness import linked

CRC = 0x1234ABCD
CACHE_LOGGER = "cfswarm.cflib_backend.toc_cache"


def cflib_toc(kind: str) -> dict:
    """A small TOC as cflib builds it from the drone's item replies (type byte, group NUL name NUL)."""
    element_class = ParamTocElement if kind == "param" else LogTocElement
    replies = [(0x06, "posCtlPid", "xKp"), (0x48, "deck", "bcLoco"), (0x16, "kalman", "resetEstimation")] if kind == "param" \
        else [(0x07, "stateEstimate", "x"), (0x02, "supervisor", "info"), (0x01, "loco", "mode")]
    toc: dict = {}
    for ident, (type_byte, group, name) in enumerate(replies):
        element = element_class(ident, bytes((type_byte,)) + f"{group}\0{name}\0".encode())
        toc.setdefault(group, {})[name] = element
    return toc


def plain(toc: dict) -> dict:
    """Every field cflib reads from an element, per complete name."""
    return {
        f"{group}.{name}": (e.ident, e.group, e.name, e.ctype, e.pytype, e.access, getattr(e, "extended", None), type(e))
        for group, elements in toc.items() for name, e in elements.items()
    }


def cache_warnings(caplog) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.name == CACHE_LOGGER and r.levelno == logging.WARNING]


def items_served(server) -> tuple[int, int]:
    return server.firmware.log.toc_items_served, server.firmware.param.toc_items_served


def hostile_document(marker) -> str:
    """cflib's own cache format whose __class__ creates `marker` when cflib's TocCache evals it."""
    payload = f"__import__('pathlib').Path({str(marker)!r}).touch() or LogTocElement"
    element = {"__class__": payload, "ident": 0, "group": "pm", "name": "vbat", "ctype": "float", "pytype": "<f", "access": 0}
    return json.dumps({"pm": {"vbat": element}})


@pytest.mark.parametrize("kind", ["log", "param"])
def test_a_toc_written_then_read_gives_back_every_field_cflib_uses(tmp_path, kind):
    cache = TocCache(tmp_path, kind)
    toc = cflib_toc(kind)
    cache.insert(CRC, toc)
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{kind}-{CRC:08X}.json"]
    assert plain(cache.fetch(CRC)) == plain(toc)
    assert cache.fetch(CRC + 1) is None
    assert TocCache(tmp_path, "param" if kind == "log" else "log").fetch(CRC) is None


def corrupt(document: dict, change) -> dict:
    change(document)
    return document


BAD_DOCUMENTS = {
    "an extra __class__": lambda d: d["items"][0].update({"__class__": "os.system('touch pwned')"}),
    "another crc": lambda d: d.update(crc=CRC + 1),
    "the other kind": lambda d: d.update(kind="log"),
    "another format": lambda d: d.update(format="cflib"),
    "an id twice": lambda d: d["items"][1].update(id=0),
    "an id that is a bool": lambda d: d["items"][0].update(id=False),
    "an id past u16": lambda d: d["items"][0].update(id=70000),
    "an unknown type": lambda d: d["items"][0].update(type="int128_t"),
    "an access flag not on the wire": lambda d: d["items"][0].update(access=2),
    "extended not a bool": lambda d: d["items"][0].update(extended=1),
    "a dotted name": lambda d: d["items"][0].update(name="x.y"),
    "a path as group": lambda d: d["items"][0].update(group="../../etc"),
    "a name too long for a TOC reply": lambda d: d["items"][0].update(name="n" * 30),
    "a name twice": lambda d: d["items"][1].update(group="posCtlPid", name="xKp"),
    "items not a list": lambda d: d.update(items={"0": {}}),
    "a missing field": lambda d: d["items"][0].pop("access"),
}


@pytest.mark.parametrize("change", BAD_DOCUMENTS.values(), ids=BAD_DOCUMENTS.keys())
def test_a_file_with_any_field_wrong_is_a_miss_with_one_warning_line(tmp_path, caplog, change):
    cache = TocCache(tmp_path, "param")
    cache.insert(CRC, cflib_toc("param"))
    path = cache.path_of(CRC)
    path.write_text(json.dumps(corrupt(json.loads(path.read_text()), change)))
    assert cache.fetch(CRC) is None
    [warning] = cache_warnings(caplog)
    assert path.name in warning and "\n" not in warning
    assert not (tmp_path / "pwned").exists()


BAD_FILES = {
    "truncated": lambda path: path.write_bytes(path.read_bytes()[:50]),
    "empty": lambda path: path.write_bytes(b""),
    "not UTF-8": lambda path: path.write_bytes(b"\xff\xfe\x00{"),
    "a JSON list": lambda path: path.write_text("[]"),
    "nested 100k deep": lambda path: path.write_text("[" * 100_000 + "]" * 100_000),
    "huge": lambda path: path.write_bytes(b" " * (MAX_FILE_BYTES + 1)),
    "a symlink to another file": lambda path: (path.unlink(), path.symlink_to(path.with_name("elsewhere.json"))),
    "a FIFO": lambda path: (path.unlink(), os.mkfifo(path)),
    "a directory": lambda path: (path.unlink(), path.mkdir()),
}


@pytest.mark.parametrize("spoil", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_a_file_that_is_not_one_whole_cache_document_is_a_miss_with_one_warning(tmp_path, caplog, spoil):
    cache = TocCache(tmp_path, "log")
    cache.insert(CRC, cflib_toc("log"))
    path = cache.path_of(CRC)
    path.with_name("elsewhere.json").write_bytes(path.read_bytes())
    spoil(path)
    assert cache.fetch(CRC) is None
    [warning] = cache_warnings(caplog)
    assert path.name in warning and "\n" not in warning


def test_a_toc_that_could_not_be_read_back_is_not_written(tmp_path, caplog):
    toc = cflib_toc("log")
    toc["loco"]["mode"].name = "mode.x"
    TocCache(tmp_path, "log").insert(CRC, toc)
    assert list(tmp_path.iterdir()) == []
    assert len(cache_warnings(caplog)) == 1


def test_an_unwritable_cache_directory_is_a_warning_not_an_error(tmp_path, caplog):
    blocker = tmp_path / "file"
    blocker.write_text("")
    TocCache(blocker / "toc", "param").insert(CRC, cflib_toc("param"))
    assert len(cache_warnings(caplog)) == 1


def test_a_planted_code_running_cache_file_runs_nothing_and_is_rewritten_from_the_drone(one_drone, cache_dir, tmp_path, caplog):
    firmware = one_drone.firmware
    proof = tmp_path / "cflib-ran-it"
    (tmp_path / "proof").mkdir()
    (tmp_path / "proof" / f"{CRC:08X}.json").write_text(hostile_document(proof))
    CflibTocCache(rw_cache=str(tmp_path / "proof")).fetch(CRC)
    assert proof.exists(), "the planted document is a real exploit of cflib's own TocCache"

    marker = tmp_path / "pwned"
    planted = []
    for kind, crc in (("log", firmware.log_toc.crc), ("param", firmware.param_toc.crc)):
        for name in (f"{crc:08X}.json", f"{kind}-{crc:08X}.json"):  # cflib's file name and cfswarm's
            (cache_dir / name).write_text(hostile_document(marker))
            planted.append(cache_dir / name)
    with linked(one_drone.uris, cache_dir) as [link]:
        assert link.cf.param.get_value("posCtlPid.thrustBase") == "36000"
    assert not marker.exists()
    assert all(count > 0 for count in items_served(one_drone))
    assert len(cache_warnings(caplog)) == 2
    assert TocCache(cache_dir, "log").fetch(firmware.log_toc.crc) is not None
    assert len(TocCache(cache_dir, "param").fetch(firmware.param_toc.crc)["posCtlPid"]) > 0


def test_a_warm_cache_lets_the_transport_connect_without_downloading_a_toc(one_drone, cache_dir, caplog):
    with linked(one_drone.uris, cache_dir):
        pass
    downloaded = items_served(one_drone)
    transport = CflibTransport(one_drone.uris, connect_timeout_s=20.0, cache_dir=cache_dir)
    try:
        transport.connect()
        assert transport.links[0].cf.param.get_value("posCtlPid.thrustBase") == "36000"
    finally:
        transport.close()
    assert items_served(one_drone) == downloaded
    assert cache_warnings(caplog) == []


def test_a_truncated_cache_file_is_a_miss_with_a_warning_and_is_rewritten(one_drone, cache_dir, caplog):
    with linked(one_drone.uris, cache_dir):
        pass
    log_once, param_once = items_served(one_drone)
    path = TocCache(cache_dir, "param").path_of(one_drone.firmware.param_toc.crc)
    whole = path.read_bytes()
    path.write_bytes(whole[: len(whole) // 2])
    with linked(one_drone.uris, cache_dir) as [link]:
        assert link.cf.param.get_value("posCtlPid.thrustBase") == "36000"
    log_twice, param_twice = items_served(one_drone)
    assert log_twice == log_once and param_twice == 2 * param_once
    [warning] = cache_warnings(caplog)
    assert path.name in warning
    assert path.read_bytes() == whole
