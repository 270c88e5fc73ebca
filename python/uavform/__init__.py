"""uavform: consensus-based 3-D formation control of fixed-wing UAVs.

A C++ core (6-DOF airframe, trim, linearization, control design, simulation) with a
Python front end. See the README and ``docs/`` for the model and the API.
"""

from __future__ import annotations

from . import _core
from ._files import load_result
from .airframe import Airframe
from .control import ControllabilityError, controllability_report, is_controllable, lqr, place
from .covariance import NotStableError, SlotCovariance, consensus_state, noise_covariance
from .delay import DelayMargin, delay_margin
from .design import DesignMap, design_map
from .dryden import dryden_psd
from .errors import ConfigError, GuidanceError, TrimError
from .findings import Finding, UavformWarning, check
from .laws import Observation
from .linearization import (
    LinearModel,
    Mode,
    OpenLoopResult,
    TrimPoint,
    fly_open_loop,
    linearize,
    trim,
)
from .loss import MeanSquareStability, mean_square_stability
from .montecarlo import MonteCarloResult, monte_carlo
from .scenario import Scenario
from .servo import ServoGains, ServoStepResponse, design_servo, servo_step_response
from .simulation import SafetyReport, Simulation, SimulationResult, simulate
from .stability import (
    StabilityReport,
    analyze_stability,
    consensus_condition,
    critical_gamma,
    critical_leader_gain,
)
from .streaming import StreamedRun
from .topology import Topology

__version__: str = _core.__version__

__all__ = [
    "Airframe",
    "ConfigError",
    "Observation",
    "GuidanceError",
    "ControllabilityError",
    "Finding",
    "MonteCarloResult",
    "NotStableError",
    "DelayMargin",
    "delay_margin",
    "MeanSquareStability",
    "mean_square_stability",
    "Scenario",
    "ServoGains",
    "ServoStepResponse",
    "Simulation",
    "SafetyReport",
    "StreamedRun",
    "SimulationResult",
    "StabilityReport",
    "analyze_stability",
    "consensus_condition",
    "consensus_state",
    "critical_gamma",
    "critical_leader_gain",
    "Topology",
    "UavformWarning",
    "check",
    "controllability_report",
    "design_servo",
    "dryden_psd",
    "is_controllable",
    "load_result",
    "lqr",
    "monte_carlo",
    "noise_covariance",
    "design_map",
    "DesignMap",
    "SlotCovariance",
    "place",
    "servo_step_response",
    "simulate",
    "LinearModel",
    "Mode",
    "OpenLoopResult",
    "TrimError",
    "TrimPoint",
    "__version__",
    "fly_open_loop",
    "linearize",
    "trim",
]
