"""Specification of the thesis's 3-D Missions I-III (section 5.3.1) flown as `cfswarm fly` flies them: 20 agents,
per-agent gradient and Hessian estimation (Algorithm 2), Mission II's switch to a purely repulsive lattice."""

import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from cfswarm.mission import MissionError, load_mission, parse_mission
from cfswarm.record import read
from cfswarm.replay import check_record

MISSIONS = "cfswarm/missions"
N = 20


def fly_seeds(tmp_path, name: str, seeds, *extra: str) -> dict[int, tuple[int, str, str]]:
    """Fly the built-in mission once per seed as `cfswarm fly` does, two at a time (two cores); seed -> (exit, record, output)."""
    def one(seed):
        record = tmp_path / f"{name}-{seed}.arrows"
        done = subprocess.run([sys.executable, "-m", "cfswarm.cli", "fly", "--sim", "--fast", "--quiet", "--mission",
                               f"{MISSIONS}/{name}.toml", "--seed", str(seed), "--record", str(record), *extra],
                              capture_output=True, text=True, timeout=900)
        return seed, (done.returncode, str(record), done.stdout + done.stderr)

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(one, seeds))


def flock_columns(record: str, names: tuple[str, ...]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Flock-phase times (T,) and the named (T, N) columns of a record."""
    table = read(record)
    phase = table.column("phase").to_numpy(zero_copy_only=False).reshape(-1, N)[:, 0]
    flock = phase == "flock"
    columns = {c: table.column(c).to_numpy(zero_copy_only=False).reshape(-1, N)[flock] for c in ("t", *names)}
    return columns.pop("t")[:, 0].astype(float), columns


def land_gap(record: str) -> float:
    """The closest two agents came (truly) while landing: a later wave waits over its spots until it is there (an AUV
    turns before it moves sideways; seed 4 landed two 0.25 m apart when a wave went down on its way to them)."""
    table = read(record)
    land = table.column("phase").to_numpy(zero_copy_only=False).reshape(-1, N)[:, 0] == "land"
    positions = np.stack([table.column(c).to_numpy().reshape(-1, N)[land] for c in ("true_x", "true_y", "true_z")], -1)
    return float((np.linalg.norm(positions[:, :, None] - positions[:, None], axis=-1) + np.eye(N) * 1e9).min())


def truth(columns: dict[str, np.ndarray]) -> np.ndarray:
    return np.stack([columns["true_x"], columns["true_y"], columns["true_z"]], axis=-1).astype(float)


def farthest_direction_deg(offsets: np.ndarray) -> float:
    """The largest angle from any direction to the nearest agent's direction (N, 3) from a sphere's centre: below 90
    degrees, no hemisphere is empty (the 3-D level-tracking scenario's check)."""
    directions = offsets / np.linalg.norm(offsets, axis=-1, keepdims=True)
    probes = np.random.default_rng(0).normal(size=(2000, 3))
    probes /= np.linalg.norm(probes, axis=-1, keepdims=True)
    return float(np.degrees(np.arccos(np.clip(probes @ directions.T, -1.0, 1.0)).min(axis=1).max()))


def test_the_three_missions_fly_twenty_agents_in_3d_on_the_thesis_fields_with_algorithm_2():
    fields = {"mission-i-source-seeking": ([1.0, 8.0, 5.0], 1.0, None),
              "mission-ii-level-surface": ([30.0, 40.0, 10.0], 0.1, 4.9),
              "mission-iii-level-monitoring": ([30.0, 30.0, 8.0], 0.01, 3.6)}
    for name, (source, kappa, psi_ref) in fields.items():
        mission = load_mission(name)
        assert mission.n_agents == N and mission.dimension == 3
        assert (mission.flocking.gradient, mission.flocking.hessian, mission.flocking.navigation) == (
            "estimated", "estimated", "per_agent")
        np.testing.assert_allclose(mission.field.sources()[0], source)
        assert mission.field.value(np.array([[source[0] + 1.0, source[1], source[2]]]))[0] == pytest.approx(kappa)
        assert mission.psi_ref == psi_ref
    for name in fields:  # on the thesis's AUVs; I and II flock on the virtual layer's own (q, p)
        assert load_mission(name).sim.agent_model == "auv"
        assert load_mission(name).flocking.coupling == ("measured" if name.startswith("mission-iii") else "virtual")


def test_mission_i_flock_comes_to_rest_at_the_3d_source_for_every_seed(tmp_path):
    """On the AUVs, which hold their resting references within about 0.1 m (station keeping)."""
    for seed, (code, record, out) in fly_seeds(tmp_path, "mission-i-source-seeking", (1, 2, 3, 4, 5)).items():
        assert code == 0, f"seed {seed}: {out}"  # completed and its verdict met
        t, columns = flock_columns(record, ("true_x", "true_y", "true_z"))
        late = truth(columns)[t >= t[-1] - 10.0]
        assert np.linalg.norm(late.mean(axis=(0, 1)) - [1.0, 8.0, 5.0]) < 0.25, seed
        drift = np.linalg.norm(late[-1] - late[0], axis=-1) / 10.0  # 10 s of net motion, per agent
        assert np.all(drift < 0.05), (seed, drift)
        gaps = np.linalg.norm(late[:, :, None] - late[:, None], axis=-1) + np.eye(N) * 1e9
        assert gaps.min() > 0.45, seed  # a lattice of d = 1 m round the source (closest pair 0.7 m), no pile-up
        assert land_gap(record) > load_mission("mission-i-source-seeking").safety.min_separation_m, seed


def test_mission_ii_switches_to_the_repulsive_lattice_on_the_surface_and_spreads_over_it(tmp_path):
    """Seed 1: the switch within 25 s (at the AUVs' 0.4 m/s cap), once, in the record's events; lambda_2 falls after it (links break, Figure
    5.7); the agents then cover the sphere (no hemisphere empty, closest pair near the switched d = 5.3 m) at rest on it; and
    the record replays bit for bit through the switch."""
    code, record, out = fly_seeds(tmp_path, "mission-ii-level-surface", (1,))[1]
    assert code == 0, out
    t, columns = flock_columns(record, ("true_x", "true_y", "true_z", "lambda2", "event"))
    switched = [k for k, events in enumerate(columns["event"]) if any(e and "lattice switched" in e for e in events)]
    assert len(switched) == 1
    at = t[switched[0]] - t[0]
    assert 5.0 < at < 25.0, at
    lambda2 = columns["lambda2"][:, 0].astype(float)
    late = t >= t[-1] - 30.0
    assert lambda2[late].max() < 0.5 * lambda2[: switched[0] + 1].max()
    positions = truth(columns)[late]
    offsets = positions - [30.0, 40.0, 10.0]
    radius = np.linalg.norm(offsets, axis=-1).mean(axis=0)
    assert np.all(np.abs(radius - 7.0) < 0.6), radius
    assert farthest_direction_deg(offsets.mean(axis=0)) < 60.0
    mean = positions.mean(axis=0)
    gaps = np.linalg.norm(mean[:, None] - mean[None], axis=-1) + np.eye(N) * 1e9
    assert gaps.min() > 5.0
    ticks, difference = check_record(read(record), record)
    assert difference is None and ticks == t.size


def test_mission_ii_puts_every_agent_on_the_sphere_and_apart_for_every_seed(tmp_path):
    """With the switched spacing under the Tammes bound (5.3 m; twenty points on this sphere keep at most 5.63 m), no
    agent is squeezed off it: at d = r = 6 m, the thesis's, one ended 2 m from the centre in seeds 2-5."""
    for seed, (code, record, out) in fly_seeds(tmp_path, "mission-ii-level-surface", (2, 3, 4, 5)).items():
        assert code == 0, f"seed {seed}: {out}"  # completed and its verdict met
        t, columns = flock_columns(record, ("true_x", "true_y", "true_z"))
        final = truth(columns)[-1]
        radius = np.linalg.norm(final - [30.0, 40.0, 10.0], axis=-1)
        assert np.all(np.abs(radius - 7.0) < 0.3), (seed, radius)
        gaps = np.linalg.norm(final[:, None] - final[None], axis=-1) + np.eye(N) * 1e9
        assert gaps.min() > 0.75 * 5.3, (seed, gaps.min())


def test_mission_iii_auvs_circle_the_level_surface_at_alpha(tmp_path):
    mission = load_mission("mission-iii-level-monitoring")
    for seed, (code, record, out) in fly_seeds(tmp_path, "mission-iii-level-monitoring", (1, 2)).items():
        assert code == 0, f"seed {seed}: {out}"
        t, columns = flock_columns(record, ("true_x", "true_y", "true_z"))
        late = truth(columns)[t >= t[-1] - 30.0]
        error = np.abs(mission.field.value(late.reshape(-1, 3)) - 3.6).reshape(late.shape[:2]).mean(axis=0)
        assert np.all(error < 0.9), (seed, error)
        offset = late.mean(axis=1)[:, :2] - [30.0, 30.0]  # the flock's centroid round the sphere's axis
        angle = np.unwrap(np.arctan2(offset[:, 1], offset[:, 0]))
        rate = np.polyfit(t[t >= t[-1] - 30.0], angle, 1)[0]
        assert rate > 0.0  # counter-clockwise seen from above, as R turns the gradient
        assert rate * np.linalg.norm(offset, axis=1).mean() == pytest.approx(0.6, abs=0.1)
        gaps = np.linalg.norm(late[:, :, None] - late[:, None], axis=-1) + np.eye(N) * 1e9
        assert gaps.min() > mission.safety.min_separation_m, seed


@pytest.mark.parametrize("switch, key, message", [
    ({"d": 6.0, "level_error": -1.0}, "flocking.switch.level_error", "must be > 0"),
    ({"d": 6.0, "r": 4.0, "level_error": 1.0}, "flocking.switch.r", "must be >= the spacing d"),
    ({"level_error": 1.0}, "flocking.switch.d", "is required"),
    ({"d": 6.0, "level_error": 1.0, "hold_s": 500.0}, "flocking.switch.hold_s", "could never switch"),
    ({"d": 6.0, "level_error": 1.0, "after": 1.0}, "flocking.switch.after", "unknown key"),
    ("soon", "flocking.switch", "must be a table"),
])
def test_a_bad_switch_is_refused_naming_its_key(switch, key, message):
    raw = load_mission("mission-ii-level-surface").raw
    raw["flocking"]["switch"] = switch
    with pytest.raises(MissionError, match=message) as refused:
        parse_mission(raw, "<test>", "test", None)
    assert refused.value.key == key


def test_only_a_level_tracking_mission_may_switch_and_the_cli_exits_2_before_anything_flies(tmp_path):
    raw = load_mission("mission-i-source-seeking").raw
    raw["flocking"]["switch"] = {"d": 1.2, "level_error": 1.0}
    with pytest.raises(MissionError, match="only a level_tracking mission switches") as refused:
        parse_mission(raw, "<test>", "test", None)
    assert refused.value.key == "flocking.switch"
    text = (load_mission("mission-ii-level-surface").base_dir / "mission-ii-level-surface.toml").read_text()
    bad = tmp_path / "bad-switch.toml"
    bad.write_text(text.replace("level_error = 3.5", "level_error = -3.5"))
    done = subprocess.run([sys.executable, "-m", "cfswarm.cli", "fly", "--sim", "--fast", "--quiet", "--mission",
                           str(bad), "--record", str(tmp_path / "never.arrows")], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 2
    assert "flocking.switch.level_error" in done.stderr and "nothing flew" in done.stderr
    assert not (tmp_path / "never.arrows").exists()
