"""The firmware configuration as data: param files, LPS anchor layouts, Crazyflie 2.1 constants.

Read by the ground station (to configure drones) and by the simulator (to behave like them);
the loaders here validate what they read and name the file and key on any error.
"""

from firmware_params.anchors import AnchorLayout, load_anchors, DEFAULT_ANCHORS
from firmware_params.errors import ConfigError, DATA_DIR
from firmware_params.param_file import check_params_against_firmware, load_param_file, DEFAULT_FLIGHT_PARAMS

__all__ = [
    "AnchorLayout",
    "check_params_against_firmware",
    "ConfigError",
    "DATA_DIR",
    "DEFAULT_ANCHORS",
    "DEFAULT_FLIGHT_PARAMS",
    "load_anchors",
    "load_param_file",
]

from firmware_params.constants import CrazyflieConstants, load_crazyflie_constants, DEFAULT_CRAZYFLIE_CONSTANTS
from firmware_params.param_table import ParamSpec, load_param_table, DEFAULT_PARAM_TABLE

__all__ += [
    "CrazyflieConstants",
    "DEFAULT_CRAZYFLIE_CONSTANTS",
    "DEFAULT_PARAM_TABLE",
    "ParamSpec",
    "load_crazyflie_constants",
    "load_param_table",
]
