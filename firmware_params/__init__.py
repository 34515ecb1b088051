"""The firmware configuration as data: param files, LPS anchor layouts, Crazyflie 2.1 constants.

Read by the ground station (to configure drones) and by the simulator (to behave like them);
the loaders here validate what they read and name the file and key on any error.
"""

from firmware_params.anchors import AnchorLayout, load_anchors, DEFAULT_ANCHORS
from firmware_params.errors import ConfigError, DATA_DIR, is_finite, read_tagged_yaml, read_yaml
from firmware_params.param_file import (
    DEFAULT_FLIGHT_PARAMS,
    check_params_against_anchors,
    check_params_against_firmware,
    load_param_file,
)

__all__ = [
    "AnchorLayout",
    "check_params_against_anchors",
    "check_params_against_firmware",
    "ConfigError",
    "DATA_DIR",
    "DEFAULT_ANCHORS",
    "DEFAULT_FLIGHT_PARAMS",
    "is_finite",
    "load_anchors",
    "load_param_file",
    "read_tagged_yaml",
    "read_yaml",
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
