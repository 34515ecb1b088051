"""cfswarm's TOC cache for cflib: plain JSON data per TOC kind and CRC, checked field by field on read.

cflib's own TocCache builds each element with `eval` of a class name stored in the file, so an
edited cache file runs code on the next connect. This cache stores only names, ids, types and
access flags, rebuilds cflib's element classes itself, and treats any file it cannot fully
vouch for as a miss (one warning line), so the TOC is fetched from the drone and the file rewritten.
"""

from __future__ import annotations

import json
import logging
import os
import re
import stat
import tempfile
from pathlib import Path
from typing import Any

from cflib.crazyflie import Crazyflie
from cflib.crazyflie.log import LogTocElement
from cflib.crazyflie.param import ParamTocElement

logger = logging.getLogger(__name__)

FORMAT = "cfswarm-toc"
VERSION = 1
MAX_FILE_BYTES = 4 * 1024 * 1024  # a real TOC is ~100 kB; anything larger is not one of ours
MAX_ITEMS = 65536  # TOC ids are u16 on the wire (protocol >= 4)
MAX_CRC = 0xFFFFFFFF
NAME_CHARS = 24  # a TOC item reply has room for 24 characters of group and name together (30-byte CRTP payload)
NAME = re.compile(r"[A-Za-z0-9_]+")  # firmware groups and names are C tokens: no dot, space or NUL

# Per kind: cflib's element class, the C type names the wire can carry, the access flag values, the item keys.
KINDS: dict[str, tuple[type, dict[str, str], frozenset[int], frozenset[str]]] = {
    "log": (
        LogTocElement,
        {ctype: pytype for ctype, pytype, _size in LogTocElement.types.values()},
        frozenset({0, 0x10}),  # cflib keeps the raw bit: type byte & 0x10
        frozenset({"id", "group", "name", "type", "access"}),
    ),
    "param": (
        ParamTocElement,
        {ctype: pytype for ctype, pytype in ParamTocElement.types.values()},
        frozenset({ParamTocElement.RW_ACCESS, ParamTocElement.RO_ACCESS}),
        frozenset({"id", "group", "name", "type", "access", "extended"}),
    ),
}
TOP_KEYS = frozenset({"format", "version", "kind", "crc", "items"})


class CacheFileError(ValueError):
    """A cache file that is not exactly what this cache writes for the TOC asked for."""


class TocCache:
    """cflib's TocCache interface (fetch/insert by CRC) for one TOC kind ("log" or "param"), files in `directory`."""

    def __init__(self, directory: Path | str, kind: str):
        if kind not in KINDS:
            raise ValueError(f"TOC kind must be one of {sorted(KINDS)}, got {kind!r}")
        self.directory = Path(directory)
        self.kind = kind

    def path_of(self, crc: int) -> Path:
        """The one file that may hold the TOC with this CRC: `<kind>-<CRC as 8 hex digits>.json` in the directory."""
        if isinstance(crc, bool) or not isinstance(crc, int) or not 0 <= crc <= MAX_CRC:
            raise CacheFileError(f"a TOC CRC is a 32-bit unsigned integer, got {crc!r}")
        return self.directory / f"{self.kind}-{crc:08X}.json"

    def fetch(self, crc: int) -> dict[str, dict[str, Any]] | None:
        """The TOC (group -> name -> cflib element) cached for crc, or None; a file that fails any check is a miss."""
        try:
            path = self.path_of(crc)
        except CacheFileError as exc:
            logger.warning("TOC cache not consulted: %s", exc)
            return None
        try:
            data = _read_capped(path)
        except FileNotFoundError:
            return None
        except OSError as exc:
            return _miss(path, exc.strerror or str(exc))
        try:
            return self.decode(json.loads(data), crc)
        except RecursionError:
            return _miss(path, "nested too deep")
        except ValueError as exc:  # json's errors, bad UTF-8 and every field check (CacheFileError)
            return _miss(path, str(exc))

    def insert(self, crc: int, toc: dict[str, dict[str, Any]]) -> None:
        """Write the TOC fetched from the drone atomically (temp file + rename); never raises into cflib's thread."""
        try:
            path = self.path_of(crc)
        except CacheFileError as exc:
            logger.warning("TOC not cached: %s", exc)
            return
        try:
            document = self.encode(toc, crc)
            self.decode(document, crc)  # what could not be read back is not worth writing
        except (AttributeError, TypeError, CacheFileError) as exc:
            logger.warning("TOC %s not cached: the drone's TOC does not pass the cache's checks (%s)", path.name, _one_line(exc))
            return
        try:
            self.directory.mkdir(mode=0o700, parents=True, exist_ok=True)
            _write_atomically(path, json.dumps(document, indent=1).encode())
        except OSError as exc:
            logger.warning("TOC %s not cached: %s", path, _one_line(exc))

    def encode(self, toc: dict[str, dict[str, Any]], crc: int) -> dict[str, Any]:
        """The file's JSON document for a cflib TOC (group -> name -> element)."""
        items = []
        for elements in toc.values():
            for element in elements.values():
                item = {"id": element.ident, "group": element.group, "name": element.name, "type": element.ctype,
                        "access": element.access}
                if self.kind == "param":
                    item["extended"] = element.extended
                items.append(item)
        items.sort(key=lambda item: item["id"])
        return {"format": FORMAT, "version": VERSION, "kind": self.kind, "crc": crc, "items": items}

    def decode(self, document: Any, crc: int) -> dict[str, dict[str, Any]]:
        """cflib's TOC from a file's JSON document; raises CacheFileError naming the first field that is wrong."""
        element_class, pytypes, accesses, item_keys = KINDS[self.kind]
        _require_keys(document, TOP_KEYS, "the file")
        if document["format"] != FORMAT or document["version"] != VERSION:
            raise CacheFileError(f"not a {FORMAT} version {VERSION} file")
        if document["kind"] != self.kind:
            raise CacheFileError(f"holds a {document['kind']!r:.40} TOC, not the {self.kind!r} TOC")
        if not _is_int(document["crc"]) or document["crc"] != crc:
            raise CacheFileError(f"holds the TOC with CRC {document['crc']!r:.40}, not {crc:08X}")
        items = document["items"]
        if not isinstance(items, list) or len(items) > MAX_ITEMS:
            raise CacheFileError(f"items: a list of at most {MAX_ITEMS} TOC items expected")
        toc: dict[str, dict[str, Any]] = {}
        seen_ids: set[int] = set()
        for index, item in enumerate(items):
            where = f"items[{index}]"
            _require_keys(item, item_keys, where)
            ident, group, name, ctype, access = (item[key] for key in ("id", "group", "name", "type", "access"))
            if not _is_int(ident) or not 0 <= ident < MAX_ITEMS or ident in seen_ids:
                raise CacheFileError(f"{where}.id: a unique integer in 0..{MAX_ITEMS - 1} expected, got {ident!r}")
            for key, text in (("group", group), ("name", name)):
                if not isinstance(text, str) or not NAME.fullmatch(text):
                    raise CacheFileError(f"{where}.{key}: letters, digits or _ expected, got {text!r:.40}")
            if len(group) + len(name) > NAME_CHARS:
                raise CacheFileError(f"{where}: {group}.{name} is longer than a TOC item can carry ({NAME_CHARS} characters)")
            if name in toc.get(group, {}):
                raise CacheFileError(f"{where}: {group}.{name} appears twice")
            if not isinstance(ctype, str) or ctype not in pytypes:
                raise CacheFileError(f"{where}.type: one of {sorted(pytypes)} expected, got {ctype!r:.40}")
            if not _is_int(access) or access not in accesses:
                raise CacheFileError(f"{where}.access: one of {sorted(accesses)} expected, got {access!r:.40}")
            element = element_class()
            element.ident, element.group, element.name = ident, group, name
            element.ctype, element.pytype, element.access = ctype, pytypes[ctype], access
            if self.kind == "param":
                if not isinstance(item["extended"], bool):
                    raise CacheFileError(f"{where}.extended: true or false expected, got {item['extended']!r:.40}")
                element.extended = item["extended"]
            seen_ids.add(ident)
            toc.setdefault(group, {})[name] = element
        return toc


def use_toc_cache(cf: Crazyflie, directory: Path | str) -> None:
    """Make cf take its log and param TOCs from cfswarm's cache in directory, one TocCache per kind.

    Crazyflie hands its own (eval-ing) TocCache to log.refresh_toc and param.refresh_toc; these
    two public methods are wrapped on this instance so the cache they receive is ours instead.
    Create cf without ro_cache/rw_cache so cflib's cache never opens a file.
    """
    for service, kind in ((cf.log, "log"), (cf.param, "param")):
        cache = TocCache(directory, kind)
        refresh = service.refresh_toc

        def refresh_with_cache(done, _cflib_cache, refresh=refresh, cache=cache) -> None:
            refresh(done, cache)

        service.refresh_toc = refresh_with_cache


def _read_capped(path: Path) -> bytes:
    """The bytes of a regular file (no symlink, FIFO or device), at most MAX_FILE_BYTES of them."""
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    with os.fdopen(fd, "rb") as file:
        if not stat.S_ISREG(os.fstat(file.fileno()).st_mode):
            raise OSError("not a regular file")
        data = file.read(MAX_FILE_BYTES + 1)
    if len(data) > MAX_FILE_BYTES:
        raise OSError(f"larger than {MAX_FILE_BYTES} bytes")
    return data


def _write_atomically(path: Path, data: bytes) -> None:
    """Write data to a temp file beside path, then rename it over path: a reader sees the old file or the new one."""
    fd, temp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.replace(temp, path)
    except BaseException:
        os.unlink(temp)
        raise


def _require_keys(value: Any, keys: frozenset[str], where: str) -> None:
    if not isinstance(value, dict) or set(value) != keys:
        found = sorted(map(str, value)) if isinstance(value, dict) else type(value).__name__
        raise CacheFileError(f"{where}: an object with exactly {sorted(keys)} expected, got {found!s:.80}")


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


def _miss(path: Path, reason: str) -> None:
    logger.warning("TOC cache file %s ignored (%s); fetching the TOC from the drone and rewriting it", path, " ".join(reason.split()))
    return None
