"""Landing a 3-D flock of Crazyflies: before, a drone above another landed straight onto it (level-tracking-3d seed
1006: 0.05 m apart on the floor)."""

import numpy as np
import tomllib

from cfswarm.mission import BUILTIN_DIR
from cfswarm.record import read
from faults import fly_in_process


def test_drones_stacked_on_the_sphere_land_in_waves_on_spots_apart(tmp_path):
    raw = tomllib.loads((BUILTIN_DIR / "level-tracking-3d.toml").read_text())
    raw["sim"]["seed"] = 1006
    flight = fly_in_process(raw, tmp_path / "lt3d.arrows")
    assert flight.result.completed and flight.result.landed.all()
    table = read(flight.record)
    n = flight.mission.n_agents
    phase = table.column("phase").to_numpy(zero_copy_only=False).reshape(-1, n)[:, 0]
    truth = np.stack([table.column(c).to_numpy().reshape(-1, n) for c in ("true_x", "true_y", "true_z")], -1)
    landing = truth[phase == "land"]
    gaps = np.linalg.norm(landing[:, :, None] - landing[:, None], axis=-1) + np.eye(n) * 1e9
    assert gaps.min() > 0.4, gaps.min()
    assert np.all(flight.final_true[:, 2] < 0.05)
    events = [e for e in table.column("event").to_pylist() if e and "landing in" in e]
    assert len(events) == 1 and "the lowest first" in events[0]
