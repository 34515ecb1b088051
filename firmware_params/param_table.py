"""The firmware's param table (firmware_params.yaml): each param's TOC type, flags, default and source."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path


from firmware_params.errors import ConfigError, DATA_DIR, read_tagged_yaml

DEFAULT_PARAM_TABLE = DATA_DIR / "firmware_params.yaml"

# Param TOC type codes without flags (crazyflie-facts C.1) -> (struct format, is_float).
PARAM_TYPES = {
    0x08: ("<B", False),
    0x09: ("<H", False),
    0x0A: ("<L", False),
    0x0B: ("<Q", False),
    0x00: ("<b", False),
    0x01: ("<h", False),
    0x02: ("<i", False),
    0x03: ("<q", False),
    0x05: ("<e", True),
    0x06: ("<f", True),
    0x07: ("<d", True),
}
PARAM_FLAG_EXTENDED = 0x10
PARAM_FLAG_READONLY = 0x40
EXTENDED_TYPE_PERSISTENT = 0x01
MAX_GROUP_AND_NAME_LENGTH = 24


@dataclass(frozen=True)
class ParamSpec:
    """One firmware param: `group.name`, base type code, flags, default value and its source."""

    group: str
    name: str
    type_code: int
    readonly: bool
    persistent: bool
    default: float
    source: str

    @property
    def full_name(self) -> str:
        return f"{self.group}.{self.name}"

    @property
    def toc_type(self) -> int:
        """The type byte the TOC reports: base code | 0x10 if persistent (extended) | 0x40 if read-only."""
        return self.type_code | (PARAM_FLAG_EXTENDED if self.persistent else 0) | (PARAM_FLAG_READONLY if self.readonly else 0)

    @property
    def struct_format(self) -> str:
        return PARAM_TYPES[self.type_code][0]

    @property
    def is_float(self) -> bool:
        return PARAM_TYPES[self.type_code][1]


def load_param_table(path: str | Path | None = None) -> tuple[ParamSpec, ...]:
    """Read firmware_params.yaml in TOC order; refuse unknown types, duplicates and names the TOC cannot carry."""
    path = Path(path) if path is not None else DEFAULT_PARAM_TABLE
    data = read_tagged_yaml(path, "param table", "firmware_param_table")
    entries = data.get("params")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(path, "params", "must be a list of {group, name, type, readonly, persistent, default, source}")
    specs: list[ParamSpec] = []
    seen: set[str] = set()
    expected = {"group", "name", "type", "readonly", "persistent", "default", "source"}
    for index, entry in enumerate(entries):
        key = f"params[{index}]"
        if not isinstance(entry, dict) or set(entry) != expected:
            raise ConfigError(path, key, f"needs exactly the keys {', '.join(sorted(expected))}")
        group, name = entry["group"], entry["name"]
        if not (isinstance(group, str) and isinstance(name, str) and group and name):
            raise ConfigError(path, key, "group and name must be non-empty strings")
        full = f"{group}.{name}"
        if full in seen:
            raise ConfigError(path, full, "listed twice")
        if len(group) + len(name) > MAX_GROUP_AND_NAME_LENGTH:
            raise ConfigError(path, full, f"group + name longer than {MAX_GROUP_AND_NAME_LENGTH} characters does not fit a TOC packet")
        if entry["type"] not in PARAM_TYPES:
            raise ConfigError(path, f"{full}.type", f"unknown param type code {entry['type']!r} (see crazyflie-facts C.1)")
        if not isinstance(entry["readonly"], bool) or not isinstance(entry["persistent"], bool):
            raise ConfigError(path, full, "readonly and persistent must be true or false")
        default = entry["default"]
        if isinstance(default, bool) or not isinstance(default, (int, float)) or not math.isfinite(default):
            raise ConfigError(path, f"{full}.default", f"must be a finite number, got {default!r}")
        if not isinstance(entry["source"], str) or not entry["source"].strip():
            raise ConfigError(path, f"{full}.source", "every param needs a source")
        seen.add(full)
        specs.append(ParamSpec(group, name, int(entry["type"]), entry["readonly"], entry["persistent"], float(default), entry["source"]))
    return tuple(specs)
