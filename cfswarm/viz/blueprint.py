"""The Rerun viewer layout of a swarm recording: the 3-D scene large, the time series and event log beside it."""

from __future__ import annotations

import numpy as np
import rerun.blueprint as rrb
from rerun.blueprint.encodings import TextLogColumn

from cfswarm.viz import paths


def swarm_blueprint(plots: list[str], arena_min: np.ndarray, arena_max: np.ndarray) -> rrb.Blueprint:
    """Layout: 3-D view (3/5 of the width) left; plots in a grid over the event log right; flight-time timeline.

    The time panel starts collapsed to its scrub bar so the views get the height; it expands with a click.

    plots: entity paths of the time series this recording has (in display order). The 3-D eye
    starts outside a corner of the arena looking at its centre, so every drone is in view.
    """
    centre = (arena_min + arena_max) / 2.0
    span = arena_max - arena_min
    eye = centre + np.array([-0.3 * span[0], -1.0 * span[1], 0.8 * max(span[0], span[1])])
    scene = rrb.Spatial3DView(
        origin=paths.WORLD,
        name="swarm",
        eye_controls=rrb.EyeControls3D(position=eye, look_target=centre, eye_up=[0.0, 0.0, 1.0]),
    )
    series = [rrb.TimeSeriesView(origin=path, name=paths.PLOT_TITLES[path]) for path in plots]
    side = rrb.Vertical(
        rrb.Grid(*series, grid_columns=2),
        rrb.TextLogView(
            origin=paths.EVENTS,
            name="events",
            columns=rrb.archetypes.TextLogColumns(
                text_log_columns=[TextLogColumn("EntityPath", visible=False), TextLogColumn("LogLevel"), TextLogColumn("Body")]
            ),
        ),
        row_shares=[4, 1],
    )
    return rrb.Blueprint(
        rrb.Horizontal(scene, side, column_shares=[3, 2]),
        rrb.TimePanel(timeline=paths.TIMELINE, state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        rrb.BlueprintPanel(state="collapsed"),
        collapse_panels=False,
    )
