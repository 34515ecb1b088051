"""Live and recorded Rerun visualization of a swarm flight: the scene, the time series, the event log.

`RerunViz` is what the mission runner feeds every tick (`cfswarm fly --viz live|FILE.rrd`);
`render_record` turns a flight record into the same recording (`cfswarm replay REC --viz ...`)
through the same logging code.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from cfswarm.viz import paths
from cfswarm.sim_config import FaultPlan
from cfswarm.tick_record import Event, Tick
from cfswarm.viz.attitude import BODY_SHAPES
from cfswarm.viz.batch import SceneScales, TickBatch
from cfswarm.viz.blueprint import swarm_blueprint
from cfswarm.viz.from_record import record_scene, record_ticks
from cfswarm.viz.scene import (FieldLike, FloorGrid, drone_colours, grid_triangles, heat_colours, level_curve_segments,
                               level_surface_rings, sample_floor, sample_vertical_slice, varies_with_height)
from cfswarm.viz.viewer import ViewerUnavailable, ensure_viewer
from firmware_params import AnchorLayout, load_crazyflie_constants

APPLICATION_ID = "cfswarm"
LIVE_TICKS_PER_BATCH = 10  # ticks buffered before one column send to the viewer (0.2 s of flight at 50 Hz)
FILE_TICKS_PER_BATCH = 50  # ticks buffered before one column send to a .rrd (1 s of flight at 50 Hz)
GRADIENT_ARROW_M = 0.3  # drawn length of the steepest gradient in the arena (or of every unit direction)
DRONE_RADIUS_M = 0.05
REFERENCE_RADIUS_M = 0.025
TRUE_RADIUS_M = 0.015
SHADOW_RADIUS_M = 0.045  # each drone's footprint on the floor, where it reads the heat map and the level curve
ANCHOR_RADIUS_M = 0.06
SOURCE_RADIUS_M = 0.07
FLOOR_OFFSET_M = 0.002  # heat map and level curve sit this far above the floor so they never flicker
FLOOR_RGB = (90, 90, 90)
ARENA_RGB = (200, 200, 200)
ANCHOR_RGB = (255, 140, 0)
SOURCE_RGB = (255, 40, 40)
LEVEL_CURVE_RGB = (255, 255, 255)
LEVEL_SURFACE_RADIUS_M = 0.004  # the rings of a level surface, thinner than the floor's level curve: a cage, not a wall
LINK_RGBA = (230, 230, 230, 160)
GRADIENT_ESTIMATED_RGB = (255, 0, 255)
GRADIENT_TRUE_RGB = (0, 220, 255)
BODY_AXES_RGB = np.array([[230, 40, 40], [40, 200, 40], [40, 80, 230]], dtype=np.uint8)  # x, y, z


class VizError(RuntimeError):
    """The visualization cannot start, or was handed data it cannot show; fly without --viz or fix what it names."""


class RerunViz:
    """Streams a flight to the Rerun viewer ("live") or into a .rrd recording, one batch of ticks at a time."""

    def __init__(
        self,
        target: str,
        *,
        n_agents: int,
        arena_min: np.ndarray,
        arena_max: np.ndarray,
        anchors: AnchorLayout | None,
        field: FieldLike | None,
        psi_ref: float | None,
        sources: np.ndarray | None,
        mission_name: str,
        simulated: bool,
        agent_model: str = "crazyflie",
        faults: FaultPlan | None = None,
    ) -> None:
        """Open the sink and log the static scene.

        arena_min, arena_max: (3,) corners of the arena; field: an object with value(q (M, 3)) -> (M,)
        and gradient(q) -> (M, 3), or None; sources: (K, 2) or (K, 3) source positions, or None;
        agent_model: the mission's [sim] agent_model, which says how a body is drawn (a real drone is a crazyflie);
        faults: the simulation's injected faults, announced in the event log at their flight times.
        """
        if n_agents < 1:
            raise VizError(f"cannot visualize {n_agents} drones; the mission needs at least one agent")
        if agent_model not in BODY_SHAPES:
            raise VizError(f"cannot draw agent_model {agent_model!r}; it is one of {', '.join(BODY_SHAPES)}")
        self.n_agents = n_agents
        self.arena_min = np.asarray(arena_min, dtype=float).reshape(3)
        self.arena_max = np.asarray(arena_max, dtype=float).reshape(3)
        self.simulated = simulated
        self.colours = drone_colours(n_agents)  # (N, 3)
        self.sources = None if sources is None else np.atleast_2d(np.asarray(sources, dtype=float))
        floor = None if field is None else sample_floor(field, self.arena_min, self.arena_max, float(self.arena_min[2]))
        scale = None
        if floor is not None:
            steepest = float(np.max(np.linalg.norm(floor.gradients, axis=-1)))
            scale = GRADIENT_ARROW_M / steepest if steepest > 0.0 else None
        scales = SceneScales(
            gradient_scale=scale,
            gradient_length_m=GRADIENT_ARROW_M,
            psi_ref=psi_ref,
            sources=self.sources,
            gravity_mps2=load_crazyflie_constants().gravity_mps2,
            floor_z=float(self.arena_min[2]) + 3 * FLOOR_OFFSET_M,
            body=BODY_SHAPES[agent_model],
        )
        self.batch = TickBatch(n_agents, LIVE_TICKS_PER_BATCH if target == "live" else FILE_TICKS_PER_BATCH, scales)
        self.closed = False

        plots = [paths.PLOT_SPEED, paths.PLOT_TRACKING_ERROR]
        plots += [paths.PLOT_DISTANCE_TO_SOURCE] if self.sources is not None else []
        plots += [paths.PLOT_PSI_ERROR] if psi_ref is not None else []
        plots += [paths.PLOT_BATTERY, paths.PLOT_LATENCY, paths.PLOT_PACKET_LOSS]
        plots += [paths.PLOT_MIN_SEPARATION, paths.PLOT_LAMBDA2]
        blueprint = swarm_blueprint(plots, self.arena_min, self.arena_max)
        self.recording = rr.RecordingStream(APPLICATION_ID)
        self._open_sink(target, blueprint)
        self.recording.send_recording_name(f"{mission_name} ({'simulated' if simulated else 'flight'})")
        self._log_scene(anchors, floor, psi_ref)
        if field is not None and varies_with_height(field, self.arena_min, self.arena_max):
            self._log_field_in_space(field, psi_ref)
        self._log_styles(plots)
        if faults is not None:
            for event in fault_events(faults):
                self.batch.add_event(event)

    def _open_sink(self, target: str, blueprint: rrb.Blueprint) -> None:
        """Connect to (or start) the local viewer for "live", or start writing a .rrd file."""
        if target == "live":
            try:
                url = ensure_viewer()
            except (OSError, ViewerUnavailable) as exc:
                raise VizError(
                    f"could not reach or start the Rerun viewer: {exc}. Record to a file instead with "
                    "--viz FILE.rrd and open it later with `rerun FILE.rrd`"
                ) from exc
            self.recording.connect_grpc(url, default_blueprint=blueprint)
            return
        if not target.endswith(".rrd"):
            raise VizError(f"--viz must be 'live', 'none' or a path ending in .rrd, got {target!r}")
        path = Path(target)
        if not path.parent.is_dir():
            raise VizError(f"cannot write the recording {target}: folder {path.parent} does not exist; create it first")
        self.recording.save(path, default_blueprint=blueprint)

    def _log_scene(self, anchors: AnchorLayout | None, floor: FloorGrid | None, psi_ref: float | None) -> None:
        """The static scene: axes convention, arena box and floor, anchors, field heat map, level curve, sources."""
        rec = self.recording
        lo, hi = self.arena_min, self.arena_max
        rec.log(paths.WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log(paths.ARENA_BOX, rr.Boxes3D(mins=[lo], sizes=[hi - lo], colors=[ARENA_RGB], fill_mode=rr.components.FillMode.MajorWireframe), static=True)
        corners = np.array([[lo[0], lo[1], lo[2]], [hi[0], lo[1], lo[2]], [hi[0], hi[1], lo[2]], [lo[0], hi[1], lo[2]]])
        rec.log(
            paths.ARENA_FLOOR,
            rr.Mesh3D(vertex_positions=corners, triangle_indices=[[0, 1, 2], [0, 2, 3]], albedo_factor=FLOOR_RGB),
            static=True,
        )
        if anchors is not None:
            rec.log(
                paths.ANCHORS,
                rr.Points3D(
                    anchors.positions,
                    radii=ANCHOR_RADIUS_M,
                    colors=[ANCHOR_RGB],
                    labels=[f"anchor {i}" for i in anchors.ids.tolist()],
                    show_labels=True,
                ),
                static=True,
            )
        if floor is not None:
            self._log_heat_mesh(paths.FIELD_HEATMAP, floor.vertices + np.array([0.0, 0.0, FLOOR_OFFSET_M]),
                                (floor.xs.size, floor.ys.size), floor.values)
            if psi_ref is not None:
                segments = level_curve_segments(floor, psi_ref) + np.array([0.0, 0.0, 2 * FLOOR_OFFSET_M])
                rec.log(paths.FIELD_LEVEL_CURVE, rr.LineStrips3D(segments, colors=[LEVEL_CURVE_RGB], radii=0.01), static=True)
        if self.sources is not None:
            marks = np.zeros((self.sources.shape[0], 3))
            marks[:, : self.sources.shape[1]] = self.sources
            if self.sources.shape[1] == 2:
                marks[:, 2] = lo[2] + 3 * FLOOR_OFFSET_M
            rec.log(
                paths.FIELD_SOURCES,
                rr.Points3D(marks, radii=SOURCE_RADIUS_M, colors=[SOURCE_RGB], labels=["source"], show_labels=True),
                static=True,
            )

    def _log_heat_mesh(self, path: str, vertices: np.ndarray, grid: tuple[int, int], values: np.ndarray) -> None:
        """A sampled grid of the field (vertices in row order over grid's two sizes) as a static heat-coloured mesh."""
        self.recording.log(
            path,
            rr.Mesh3D(vertex_positions=vertices, triangle_indices=grid_triangles(*grid),
                      vertex_colors=heat_colours(values.ravel())),
            static=True,
        )

    def _log_field_in_space(self, field: FieldLike, psi_ref: float | None) -> None:
        """A field that varies with height: its vertical cross-section through the (first) source, or the arena's
        middle, drawn on the far wall (y = arena max) so it hides no drone, and the level surface Psi = Psi_ref
        as stacked contour rings, which the drones fly on."""
        rec = self.recording
        lo, hi = self.arena_min, self.arena_max
        y = float(self.sources[0, 1]) if self.sources is not None else float(lo[1] + hi[1]) / 2.0
        plane = sample_vertical_slice(field, lo, hi, y)
        on_wall = plane.vertices.copy()
        on_wall[:, 1] = hi[1] - FLOOR_OFFSET_M
        self._log_heat_mesh(paths.FIELD_SLICE, on_wall, (plane.xs.size, plane.zs.size), plane.values)
        if psi_ref is not None:
            rings = level_surface_rings(field, lo, hi, psi_ref)
            rec.log(paths.FIELD_LEVEL_SURFACE, rr.LineStrips3D(rings, colors=[LEVEL_CURVE_RGB], radii=LEVEL_SURFACE_RADIUS_M),
                    static=True)

    def _log_styles(self, plots: list[str]) -> None:
        """Static looks of the per-tick entities: one colour and name per drone everywhere."""
        rec = self.recording
        names = [f"cf{i}" for i in range(self.n_agents)]
        colours = self.colours
        rec.log(
            paths.DRONE_ESTIMATE,
            rr.Points3D.from_fields(colors=colours, radii=DRONE_RADIUS_M, labels=names, show_labels=True),
            static=True,
        )
        rec.log(paths.DRONE_SHADOW, rr.Points3D.from_fields(colors=colours, radii=SHADOW_RADIUS_M), static=True)
        lighter = (colours.astype(int) + 255) // 2
        rec.log(paths.DRONE_REFERENCE, rr.Points3D.from_fields(colors=lighter, radii=REFERENCE_RADIUS_M), static=True)
        if self.simulated:
            darker = colours // 2
            rec.log(paths.DRONE_TRUE, rr.Points3D.from_fields(colors=darker, radii=TRUE_RADIUS_M), static=True)
        rec.log(paths.DRONE_VELOCITY, rr.Arrows3D.from_fields(colors=colours, radii=0.008), static=True)
        rec.log(paths.DRONE_TRAILS, rr.LineStrips3D.from_fields(colors=colours, radii=0.006), static=True)
        half_sizes = np.tile(self.batch.scales.body.half_sizes, (self.n_agents, 1))
        rec.log(paths.DRONE_BODY, rr.Boxes3D.from_fields(half_sizes=half_sizes, colors=colours, fill_mode=rr.components.FillMode.Solid),
                static=True)
        rec.log(paths.DRONE_BODY_FRAME, rr.Arrows3D.from_fields(colors=np.tile(BODY_AXES_RGB, (self.n_agents, 1)), radii=0.006), static=True)
        rec.log(paths.NEIGHBOUR_LINKS, rr.LineStrips3D.from_fields(colors=[LINK_RGBA]), static=True)
        rec.log(paths.GRADIENT_ESTIMATED, rr.Arrows3D.from_fields(colors=[GRADIENT_ESTIMATED_RGB], radii=0.01), static=True)
        rec.log(paths.GRADIENT_TRUE, rr.Arrows3D.from_fields(colors=[GRADIENT_TRUE_RGB], radii=0.01), static=True)
        swarm = {paths.PLOT_MIN_SEPARATION: "min separation", paths.PLOT_LAMBDA2: "lambda_2"}
        for path in plots:  # once per plot at start-up
            if path in swarm:
                rec.log(path, rr.SeriesLines(names=[swarm[path]], colors=[ARENA_RGB]), static=True)
            else:
                rec.log(path, rr.SeriesLines(names=names, colors=colours), static=True)

    def log_tick(self, tick: Tick) -> None:
        """Queue one control tick; every `ticks_per_batch` ticks the batch goes to Rerun column-wise.

        The tick's own `events` are not logged here: the runner hands every event to `log_event`
        as it happens (and also stores it on the next tick for the recorder).
        """
        if tick.state.n_agents != self.n_agents:
            raise VizError(
                f"tick at t={tick.t:.3f} s has {tick.state.n_agents} drones but the visualization was opened for "
                f"{self.n_agents}; open a new one for a different swarm"
            )
        self.batch.append(tick)
        if self.batch.full:
            self.batch.flush(self.recording)

    def log_event(self, event: Event) -> None:
        """Queue a phase change, safety intervention or injected fault for the event log."""
        self.batch.add_event(event)

    def close(self) -> None:
        """Send what is queued and finish the sink (for a .rrd: write its footer, so the file is complete)."""
        if self.closed:
            return
        self.batch.flush(self.recording)
        self.recording.flush()
        self.recording.disconnect()
        self.closed = True

    def __enter__(self) -> "RerunViz":
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()


def fault_events(faults: FaultPlan) -> list[Event]:
    """The event-log lines announcing a simulation's injected faults (mission file table [sim.faults]).

    Steady faults (loss rates, latency, outliers, a low battery) are announced at t = 0; a drone
    loss at its time; an LPS outage at its start and its end.
    """
    events = []
    for item in dataclasses.fields(FaultPlan):
        value = getattr(faults, item.name)
        if not isinstance(value, tuple) and value != item.default:
            events.append(Event(0.0, "warning", f"injected fault: sim.faults.{item.name} = {value}"))
    for start, end in faults.lps_outages:
        events.append(Event(float(start), "warning", f"injected fault: LPS outage until {end:.1f} s"))
        events.append(Event(float(end), "info", "injected fault: LPS outage over"))
    for loss in faults.drone_lost:
        events.append(Event(float(loss.t), "warning", f"injected fault: drone {loss.agent} loses its {loss.kind}", loss.agent))
    return events


def render_record(table: pa.Table, target: str, mission: dict) -> None:
    """Render a flight record (one row per tick and agent) to the viewer or a .rrd, as the live flight was."""
    scene = record_scene(table, mission)
    viz = RerunViz(target, **scene)
    with viz:
        for tick in record_ticks(table, mission):
            for event in tick.events:
                viz.log_event(event)
            viz.log_tick(tick)
