"""Mechanical assembly, adhesion laws, parameters, the reference model and the Exudyn builder of
the wheelset drive (paper: self-excited torsional vibrations of an electromechanical drive)."""
from .adhesion import EQ4_DRY, EQ4_WET, Eq4Law, PolachLaw
from .parameters import ConfigError, DriveParameters, from_dict, load_config, loads_config
from .simulate import SimulationDiverged, SimulationResult, simulate
from .timeseries import COLUMNS, TimeSeries

__all__ = ["EQ4_DRY", "EQ4_WET", "Eq4Law", "PolachLaw", "ConfigError", "DriveParameters", "from_dict",
           "load_config", "loads_config", "SimulationDiverged", "SimulationResult", "simulate", "COLUMNS",
           "TimeSeries"]
