"""The synthesised AUV cascade kept as data in firmware_params/lpv/auv_controller.npz, rebuilt when the design file changes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cfswarm.lpv.auv_controller import ScheduledController
from cfswarm.lpv.auv_parameters import DEFAULT_AUV_FILE, load_auv_design
from cfswarm.lpv.controller_cache import design_digest
from firmware_params import DATA_DIR

DEFAULT_AUV_CONTROLLER_FILE = DATA_DIR / "lpv" / "auv_controller.npz"


def store_cascade(inner: ScheduledController, outer: ScheduledController, design_file: str | Path = DEFAULT_AUV_FILE,
                  cache_file: str | Path = DEFAULT_AUV_CONTROLLER_FILE) -> None:
    """Write both loops' controllers as the cache, stamped with the digest of the design file they were built from."""
    np.savez(cache_file, **inner.arrays("inner"), **outer.arrays("outer"), design_digest=np.array(design_digest(design_file)))


def write_cascade_cache(design_file: str | Path = DEFAULT_AUV_FILE,
                        cache_file: str | Path = DEFAULT_AUV_CONTROLLER_FILE) -> tuple[ScheduledController, ScheduledController]:
    """Synthesise the cascade (section 3.2.2) from the design file and cache it (a few minutes)."""
    from cfswarm.lpv.auv_design import synthesize_cascade

    cascade = synthesize_cascade(load_auv_design(design_file))
    store_cascade(cascade.inner.controller, cascade.outer.controller, design_file, cache_file)
    return cascade.inner.controller, cascade.outer.controller


def cached_digest(cache_file: str | Path = DEFAULT_AUV_CONTROLLER_FILE) -> str:
    """The design digest a cache file carries ('' when there is no cache or it carries none)."""
    cache_file = Path(cache_file)
    if not cache_file.exists():
        return ""
    with np.load(cache_file) as data:
        return str(data["design_digest"]) if "design_digest" in data else ""


def load_cascade(design_file: str | Path = DEFAULT_AUV_FILE,
                 cache_file: str | Path = DEFAULT_AUV_CONTROLLER_FILE) -> tuple[ScheduledController, ScheduledController]:
    """(inner, outer): the cached controllers if built from this design file, otherwise a fresh synthesis, cached."""
    if cached_digest(cache_file) == design_digest(design_file):
        with np.load(cache_file) as data:
            return ScheduledController.from_arrays(data, "inner"), ScheduledController.from_arrays(data, "outer")
    return write_cascade_cache(design_file, cache_file)
