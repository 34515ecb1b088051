"""Entity paths and the timeline of a cfswarm Rerun recording: the names the logger, the layout and readers share."""

from __future__ import annotations

TIMELINE = "flight_time"  # duration timeline, seconds since the mission started

WORLD = "world"
ARENA_BOX = "world/arena/box"
ARENA_FLOOR = "world/arena/floor"
ANCHORS = "world/anchors"
FIELD_HEATMAP = "world/field/heatmap"
FIELD_LEVEL_CURVE = "world/field/level_curve"
FIELD_SOURCES = "world/field/sources"
FIELD_LEVEL_SURFACE = "world/field/level_surface"  # a field varying with height: Psi = Psi_ref as contour rings
FIELD_SLICE = "world/field/slice"  # and its vertical cross-section through the source, on the far wall

DRONE_ESTIMATE = "world/drones/estimate"
DRONE_REFERENCE = "world/drones/reference"
DRONE_TRUE = "world/drones/true"
DRONE_SHADOW = "world/drones/shadow"
DRONE_BODY = "world/drones/body"  # a box along the body axes: the true attitude where known, else the commanded one
DRONE_BODY_FRAME = "world/drones/body_frame"
DRONE_VELOCITY = "world/drones/velocity"
DRONE_TRAILS = "world/drones/trails"
NEIGHBOUR_LINKS = "world/drones/links"
GRADIENT_ESTIMATED = "world/drones/gradient/estimated"
GRADIENT_TRUE = "world/drones/gradient/true"

PLOT_SPEED = "plots/speed"
PLOT_DISTANCE_TO_SOURCE = "plots/distance_to_source"
PLOT_PSI_ERROR = "plots/psi_minus_psi_ref"
PLOT_TRACKING_ERROR = "plots/tracking_error"
PLOT_BATTERY = "plots/battery_voltage"
PLOT_LATENCY = "plots/link_latency"
PLOT_PACKET_LOSS = "plots/packet_loss"
PLOT_MIN_SEPARATION = "plots/swarm/min_separation"
PLOT_LAMBDA2 = "plots/swarm/lambda2"

EVENTS = "events"

PLOT_TITLES = {
    PLOT_SPEED: "speed (m/s)",
    PLOT_DISTANCE_TO_SOURCE: "distance to source (m)",
    PLOT_PSI_ERROR: "Psi - Psi_ref",
    PLOT_TRACKING_ERROR: "tracking error |x - q| (m)",
    PLOT_BATTERY: "battery (V)",
    PLOT_LATENCY: "link latency p95 (s)",
    PLOT_PACKET_LOSS: "packet loss (0..1)",
    PLOT_MIN_SEPARATION: "swarm: min separation (m)",
    PLOT_LAMBDA2: "swarm: lambda_2 (connectivity)",
}
