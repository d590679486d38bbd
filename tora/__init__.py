"""tora: reproduce and check 'Disturbance Observer-Based Sliding Mode Control of TORA
System for Floating Wind Turbines'."""

from .params import Config, ConfigError, load_config
from .scenarios import SCENARIOS, run_batch, run_scenario
from .sim import Result, SimulationError

__version__ = "0.1.0"

__all__ = [
    "SCENARIOS",
    "Config",
    "ConfigError",
    "Result",
    "SimulationError",
    "load_config",
    "run_batch",
    "run_scenario",
]
