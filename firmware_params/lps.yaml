# Loco Positioning System in TDoA3 mode as the simulator models it: how often anchors
# transmit, how often a tag misses a packet, and how wrong a distance difference is.
# Read by firmware_params/lps_params.py (load_lps_params); sim/lps.py uses it.
type: lps_model
version: '1'

# Transmit schedule ([LPS] bitcraze/lps-node-firmware src/uwb_tdoa_anchor3.c, crazyflie-facts F.3):
# the system-wide TX rate at the high bitrate is 400 packets/s; each anchor transmits at
# total / (anchors it hears + 1), clamped to 20..50 Hz, each interval randomised by +-10 ms.
total_rate_hz: 400.0
anchor_rate_min_hz: 20.0
anchor_rate_max_hz: 50.0
tx_randomisation_s: 0.010

# Measurement noise. 0.15 m is the standard deviation the firmware assumes for a TDoA
# distance difference ([FW] src/utils/interface/tdoa/tdoaEngine.h, TDOA_ENGINE_MEASUREMENT_NOISE_STD;
# crazyflie-facts F.2). The simulator gives the error about the truth that total standard
# deviation and splits its variance between
#   white:     independent per packet (UWB timestamp jitter);
#   multipath: a smooth random function of the tag's position, one per anchor and static in
#              time, so a hovering tag sees a constant error (the reason a hovering Crazyflie
#              sits a few cm off and why users report 5-15 cm rather than the ~2 cm that
#              white noise alone would give after filtering).
# The split and the correlation length are modelling choices of this project (Bitcraze
# publishes only "accuracy in the 10 cm range", [WEB] loco-positioning-system.md), tuned so a
# hovering drone's estimate error in the default arena lands in that range (scripts/lps_stats.py).
std_m: 0.15
white_variance_share: 0.6
multipath_correlation_length_m: 0.8
multipath_features_per_anchor: 8

# Packet loss per tag and packet (collisions, weak links). TDoA3 is designed to tolerate
# collisions ([LPS] docs/functional-areas/tdoa2-vs-tdoa3.md); 5 % is a modelling choice.
packet_loss: 0.05

# Outliers (non-line-of-sight or reflected first path): with probability outlier_rate a packet's
# distance difference gets an extra error of uniform magnitude in [min, max] and random sign.
# The rate itself is a fault-injection knob (mission [sim.faults] lps_outlier_rate), 0 by default.
outlier_rate: 0.0
outlier_min_m: 0.5
outlier_max_m: 3.0
