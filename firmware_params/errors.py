"""The error every configuration loader raises, naming the file, the key and what is wrong."""

from __future__ import annotations

from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent


class ConfigError(ValueError):
    """A configuration file (mission, params, anchors) that cannot be used; nothing flies."""

    def __init__(self, source: str | Path, key: str | None, problem: str):
        self.source = str(source)
        self.key = key
        self.problem = problem
        where = f"{self.source}: {key}" if key else self.source
        super().__init__(f"{where}: {problem}")
