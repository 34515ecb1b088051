"""Rerun view of a formation flight: agents, the graph's edges, the obstacles, the leader and its path, the formation error.

The leader is green; a follower is black while an obstacle's potential reaches it and blue
otherwise, as in Figures 4.7-4.8. Each directed edge i <- j of the graph is a line between the
two agents; the plots show every agent's formation error and Figure 4.9's l2 norm.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr

from cfswarm.viz.flight_view import VizError
from cfswarm.viz.viewer import ViewerUnavailable, ensure_viewer

APPLICATION_ID = "cfswarm-formation"
TIMELINE = "flight_time"
LEADER_RGB, FOLLOWER_RGB, AVOIDING_RGB = (40, 170, 60), (50, 90, 220), (20, 20, 20)
OBSTACLE_RGB, EDGE_RGBA, PATH_RGB = (200, 60, 50), (120, 120, 120, 110), (40, 170, 60)
AGENT_RADIUS_M = 0.08
CIRCLE_POINTS = 48


class FormationViz:
    """Logs a formation flight sample by sample, live in the viewer or into a .rrd file."""

    def __init__(self, target: str, name: str, edges: list[tuple[int, int]], leader: int, centers: np.ndarray,
                 radii: np.ndarray, waypoints: np.ndarray, influence_m: float):
        self.recording = rr.RecordingStream(APPLICATION_ID)
        if target == "live":
            try:
                self.recording.connect_grpc(ensure_viewer())
            except (OSError, ViewerUnavailable) as exc:
                raise VizError(f"could not reach or start the Rerun viewer: {exc}; give --viz FILE.rrd instead") from exc
        elif target.endswith(".rrd"):
            if not Path(target).parent.is_dir():
                raise VizError(f"cannot write the recording {target}: folder {Path(target).parent} does not exist")
            self.recording.save(target)
        else:
            raise VizError(f"--viz must be 'live', 'none' or a path ending in .rrd, got {target!r}")
        self.recording.send_recording_name(f"{name} (formation)")
        self.edges = np.array(edges, dtype=int).reshape(-1, 2)
        self.leader = leader
        rec = self.recording
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        angle = np.linspace(0.0, 2 * np.pi, CIRCLE_POINTS)
        ring = np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=-1)
        flat = np.column_stack([centers, np.zeros(len(centers))]) if len(centers) else np.zeros((0, 3))
        rec.log("world/obstacles", rr.LineStrips3D([c + r * ring for c, r in zip(flat, radii)], colors=[OBSTACLE_RGB],
                                                   radii=0.02), static=True)
        rec.log("world/obstacles/reach", rr.LineStrips3D([c + (r + influence_m) * ring for c, r in zip(flat, radii)],
                                                         colors=[(200, 60, 50, 60)], radii=0.005), static=True)
        rec.log("world/leader_path", rr.LineStrips3D([np.column_stack([waypoints, np.zeros(len(waypoints))])],
                                                     colors=[PATH_RGB], radii=0.01), static=True)

    def log_sample(self, t: float, columns: dict[str, np.ndarray], avoiding: np.ndarray) -> None:
        """One recorded sample: its columns (N,) each as the record has them, and which followers are avoiding (N,)."""
        rec = self.recording
        rec.set_time(TIMELINE, duration=t)
        n = columns["x"].shape[0]
        position = np.column_stack([columns["x"], columns["y"], np.zeros(n)])
        colours = np.where(avoiding[:, None], AVOIDING_RGB, FOLLOWER_RGB)
        colours[self.leader] = LEADER_RGB
        rec.log("world/agents", rr.Points3D(position, colors=colours, radii=AGENT_RADIUS_M,
                                            labels=[str(i + 1) for i in range(n)]))
        heading = np.column_stack([np.cos(columns["heading"]), np.sin(columns["heading"]), np.zeros(n)]) * 0.25
        rec.log("world/agents/heading", rr.Arrows3D(origins=position, vectors=heading, colors=colours, radii=0.01))
        reference = np.column_stack([columns["ref_x"], columns["ref_y"], np.zeros(n)])
        rec.log("world/references", rr.Points3D(reference, colors=[(150, 150, 150)], radii=0.03))
        rec.log("world/graph_edges", rr.LineStrips3D(np.stack([position[self.edges[:, 0]], position[self.edges[:, 1]]], axis=1),
                                                     colors=[EDGE_RGBA], radii=0.008))
        rec.log("world/leader_path/point", rr.Points3D([[columns["path_x"][0], columns["path_y"][0], 0.0]],
                                                       colors=[PATH_RGB], radii=0.05))
        rec.log("plots/formation_error", rr.Scalars(np.asarray(columns["formation_error"], dtype=float)))  # a series per agent
        rec.log("plots/formation_error_l2", rr.Scalars(float(np.linalg.norm(columns["formation_error"]))))

    def close(self) -> None:
        self.recording.flush()
        self.recording.disconnect()


def graph_edges(neighbours: tuple[tuple[int, ...], ...]) -> list[tuple[int, int]]:
    """(i, j) for every agent i and neighbour j it listens to, 0-based."""
    return [(i, j) for i, row in enumerate(neighbours) for j in row]
