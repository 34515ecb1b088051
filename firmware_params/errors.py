"""The error every configuration loader raises, naming the file, the key and what is wrong.

Also what the loaders share to report it: the strict YAML read, so a syntax error names its line and
a key given twice (which PyYAML would silently resolve to the last value) is refused, and the test
for a finite number that does not overflow on a 400-digit integer.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import yaml

DATA_DIR = Path(__file__).resolve().parent


class ConfigError(ValueError):
    """A configuration file (mission, params, anchors) that cannot be used; nothing flies."""

    def __init__(self, source: str | Path, key: str | None, problem: str):
        self.source = str(source)
        self.key = key
        self.problem = problem
        where = f"{self.source}: {key}" if key else self.source
        super().__init__(f"{where}: {problem}")


def is_finite(value: int | float) -> bool:
    """Whether a parsed number is finite as a float: NaN, inf and integers beyond float range are not."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when PyYAML has it: ~10x faster to parse


def read_yaml(path: Path, what: str) -> Any:
    """The parsed YAML document in `path` (a `what`, e.g. "param file"), refusing what a pilot cannot see.

    A missing file, a directory, a binary file, a syntax error (named by its line) and a mapping key
    given twice (named by its dotted key) are ConfigErrors; PyYAML alone would keep the last duplicate.
    """
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(path, None, f"{what} not found") from None
    except IsADirectoryError:
        raise ConfigError(path, None, f"is a directory; give the path of the {what} itself") from None
    except UnicodeDecodeError:
        raise ConfigError(path, None, f"not a text file (expected a YAML {what})") from None
    loader = YAML_LOADER(text)
    try:
        root = loader.get_single_node()
    except yaml.YAMLError as exc:
        loader.dispose()
        mark = getattr(exc, "problem_mark", None)
        line = f"line {mark.line + 1}" if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        context, context_mark = getattr(exc, "context", None), getattr(exc, "context_mark", None)
        if context and context_mark is not None and mark is not None and context_mark.line != mark.line:
            problem += f", {context} that starts on line {context_mark.line + 1}"
        raise ConfigError(path, line, f"not valid YAML ({problem}); fix the syntax on that line") from None
    try:
        duplicate = _first_duplicate_key(root, "")
        if duplicate is not None:
            key, line, first_line = duplicate
            raise ConfigError(path, key, f"is given twice (lines {first_line} and {line}); keep one")
        return None if root is None else loader.construct_document(root)
    finally:
        loader.dispose()


def read_tagged_yaml(path: Path, what: str, kind: str) -> dict:
    """A YAML mapping whose `type` is `kind` and `version` is 1, the header of every firmware_params file."""
    data = read_yaml(path, what)
    if not isinstance(data, dict):
        raise ConfigError(path, None, f"expected a mapping with 'type: {kind}' and 'version: 1'")
    if data.get("type") != kind:
        raise ConfigError(path, "type", f"must be {kind!r}, got {data.get('type')!r}; check that this is the {what} you meant")
    if str(data.get("version")) != "1":
        raise ConfigError(path, "version", f"unsupported version {data.get('version')!r} (expected '1')")
    return data


def _first_duplicate_key(node: yaml.Node | None, prefix: str) -> tuple[str, int, int] | None:
    """(dotted key, its line, the line it was first given on) of the first key repeated in one mapping."""
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            name = key_node.value if isinstance(key_node, yaml.ScalarNode) else "?"
            full = f"{prefix}.{name}" if prefix else name
            line = key_node.start_mark.line + 1
            if name in seen:
                return full, line, seen[name]
            seen[name] = line
            found = _first_duplicate_key(value_node, full)
            if found is not None:
                return found
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            found = _first_duplicate_key(item, f"{prefix}[{index}]")
            if found is not None:
                return found
    return None
