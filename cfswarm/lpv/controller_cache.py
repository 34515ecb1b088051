"""The synthesised unicycle controller kept as data in firmware_params/lpv/, rebuilt when the design file changes."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from cfswarm.lpv.gridded_controller import GriddedController
from cfswarm.lpv.parameters import DEFAULT_UNICYCLE_FILE, load_unicycle_design
from firmware_params import DATA_DIR

DEFAULT_CONTROLLER_FILE = DATA_DIR / "lpv" / "unicycle_ct_controller.npz"


def design_digest(design_file: str | Path) -> str:
    """SHA-256 of the design file's bytes: the cache is valid only for the exact design it was built from."""
    return hashlib.sha256(Path(design_file).read_bytes()).hexdigest()


def store_controller(
    controller: GriddedController,
    design_file: str | Path = DEFAULT_UNICYCLE_FILE,
    cache_file: str | Path = DEFAULT_CONTROLLER_FILE,
) -> None:
    """Write a controller synthesised from design_file as the cache, stamped with the design's digest."""
    controller.save(cache_file)
    with np.load(cache_file) as data:
        arrays = dict(data)
    np.savez(cache_file, **arrays, design_digest=np.array(design_digest(design_file)))


def write_controller_cache(
    design_file: str | Path = DEFAULT_UNICYCLE_FILE, cache_file: str | Path = DEFAULT_CONTROLLER_FILE
) -> GriddedController:
    """Synthesise the continuous-time unicycle controller (Theorem 2.1) on the design's grid and cache it."""
    from cfswarm.lpv.unicycle_design import synthesize_continuous

    controller = synthesize_continuous(load_unicycle_design(design_file)).controller
    store_controller(controller, design_file, cache_file)
    return controller


def load_controller(
    design_file: str | Path = DEFAULT_UNICYCLE_FILE, cache_file: str | Path = DEFAULT_CONTROLLER_FILE
) -> GriddedController:
    """The cached controller if it was built from this design file, otherwise a fresh synthesis (about 10 s), cached."""
    cache_file = Path(cache_file)
    if cache_file.exists():
        with np.load(cache_file) as data:
            digest = str(data["design_digest"]) if "design_digest" in data else ""
        if digest == design_digest(design_file):
            return GriddedController.load(cache_file)
    return write_controller_cache(design_file, cache_file)
