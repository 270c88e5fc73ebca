"""
uavform C++ core (6-DOF airframe, trim, linearization)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AirframeParams', 'AvoidanceSpec', 'BatchControl', 'CONTROL_NAMES', 'CommSpec', 'ControllabilityError', 'ControllabilityReport', 'Conversion', 'DiffMethod', 'EventCut', 'EventKind', 'EventSpec', 'FormationFrame', 'GustSpec', 'InnerLoopDesign', 'InnerLoopSpec', 'LaplacianSpectrum', 'LeaderPath', 'LeaderSegment', 'LinearModelData', 'LinkOverride', 'LossModel', 'MAX_AGE_MISS_PROBABILITY', 'MAX_STEPS', 'MAX_SUBSTEPS', 'ModelOptions', 'NoiseCovariance', 'NoiseCovarianceMethod', 'NoiseLoopParts', 'NoiseModel', 'NoiseSpec', 'NotStableError', 'OnLoss', 'Placement', 'RIGID_MOTION_COUNT', 'STATE_NAMES', 'SampledLinearization', 'ScenarioSpec', 'SegmentKind', 'ServoConditionReport', 'ServoConfig', 'ServoDesignSpec', 'ServoGainsData', 'ServoMethod', 'SimPlant', 'Simulation', 'StabilityMethod', 'StabilityResult', 'SyncMode', 'TopologyData', 'TrimError', 'TrimPoint', 'TurbulenceCorrelation', 'TurbulenceIntensity', 'TurbulenceModel', 'TurbulenceSpec', 'UavInit', 'UavLinearization', 'WindSpec', 'aero_state_derivative', 'airframe_fields', 'analyze_stability', 'augmented_pairs', 'available_memory_bytes', 'check_servo_design', 'consensus_condition', 'consensus_state', 'controllability_report', 'critical_gamma', 'critical_leader_gain', 'cut_off_after_events', 'default_poles_lat', 'default_poles_lon', 'derivative', 'design_inner_loop', 'design_servo_lqr', 'design_servo_place', 'dryden_parameters', 'effective_max_age', 'estimator_gains', 'fly_open_loop', 'formation_matrix', 'is_controllable', 'isa_density', 'laplacian_spectrum', 'linear_model', 'linearize', 'linearize_uav', 'lqr', 'noise_covariance', 'noise_loop_parts', 'output_bytes', 'paper_uav', 'place', 'run_batch', 'sample_uav', 'servo_condition', 'servo_condition_report', 'servo_step_response', 'simulate', 'stability_margins', 'stream_normals', 'sync_default_gains', 'trim', 'trim_residual']
class AirframeParams:
    """
    Airframe parameter set (SI units, radians).
    """
    def __copy__(self) -> AirframeParams:
        ...
    def __deepcopy__(self, memo: dict) -> AirframeParams:
        ...
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first invalid field.
        """
    @property
    def C_D0(self) -> float:
        """
        zero-lift drag (informational; the polar uses C_Dp)
        """
    @C_D0.setter
    def C_D0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_D_alpha(self) -> float:
        """
        drag slope (informational; the polar is quadratic)
        """
    @C_D_alpha.setter
    def C_D_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_D_delta_e(self) -> float:
        """
        drag due to elevator [1/rad]
        """
    @C_D_delta_e.setter
    def C_D_delta_e(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_D_q(self) -> float:
        """
        drag due to pitch rate
        """
    @C_D_q.setter
    def C_D_q(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Dp(self) -> float:
        """
        parasite drag coefficient
        """
    @C_Dp.setter
    def C_Dp(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_L0(self) -> float:
        """
        lift coefficient at zero alpha
        """
    @C_L0.setter
    def C_L0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_L_alpha(self) -> float:
        """
        lift slope [1/rad]
        """
    @C_L_alpha.setter
    def C_L_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_L_delta_e(self) -> float:
        """
        lift due to elevator [1/rad]
        """
    @C_L_delta_e.setter
    def C_L_delta_e(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_L_q(self) -> float:
        """
        lift due to pitch rate
        """
    @C_L_q.setter
    def C_L_q(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Y0(self) -> float:
        """
        side force at zero sideslip
        """
    @C_Y0.setter
    def C_Y0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Y_beta(self) -> float:
        """
        side force due to sideslip [1/rad]
        """
    @C_Y_beta.setter
    def C_Y_beta(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Y_delta_a(self) -> float:
        """
        side force due to aileron [1/rad]
        """
    @C_Y_delta_a.setter
    def C_Y_delta_a(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Y_delta_r(self) -> float:
        """
        side force due to rudder [1/rad]
        """
    @C_Y_delta_r.setter
    def C_Y_delta_r(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Y_p(self) -> float:
        """
        side force due to roll rate
        """
    @C_Y_p.setter
    def C_Y_p(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_Y_r(self) -> float:
        """
        side force due to yaw rate
        """
    @C_Y_r.setter
    def C_Y_r(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_l0(self) -> float:
        """
        rolling moment at zero sideslip
        """
    @C_l0.setter
    def C_l0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_l_beta(self) -> float:
        """
        dihedral effect [1/rad]
        """
    @C_l_beta.setter
    def C_l_beta(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_l_delta_a(self) -> float:
        """
        aileron effectiveness [1/rad]
        """
    @C_l_delta_a.setter
    def C_l_delta_a(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_l_delta_r(self) -> float:
        """
        roll due to rudder [1/rad]
        """
    @C_l_delta_r.setter
    def C_l_delta_r(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_l_p(self) -> float:
        """
        roll damping
        """
    @C_l_p.setter
    def C_l_p(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_l_r(self) -> float:
        """
        roll due to yaw rate
        """
    @C_l_r.setter
    def C_l_r(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_m0(self) -> float:
        """
        pitching moment at zero alpha
        """
    @C_m0.setter
    def C_m0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_m_alpha(self) -> float:
        """
        pitch stiffness [1/rad]
        """
    @C_m_alpha.setter
    def C_m_alpha(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_m_delta_e(self) -> float:
        """
        elevator effectiveness [1/rad]
        """
    @C_m_delta_e.setter
    def C_m_delta_e(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_m_q(self) -> float:
        """
        pitch damping
        """
    @C_m_q.setter
    def C_m_q(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_n0(self) -> float:
        """
        yawing moment at zero sideslip
        """
    @C_n0.setter
    def C_n0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_n_beta(self) -> float:
        """
        weathercock stability [1/rad]
        """
    @C_n_beta.setter
    def C_n_beta(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_n_delta_a(self) -> float:
        """
        adverse yaw [1/rad]
        """
    @C_n_delta_a.setter
    def C_n_delta_a(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_n_delta_r(self) -> float:
        """
        rudder effectiveness [1/rad]
        """
    @C_n_delta_r.setter
    def C_n_delta_r(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_n_p(self) -> float:
        """
        yaw due to roll rate
        """
    @C_n_p.setter
    def C_n_p(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_n_r(self) -> float:
        """
        yaw damping
        """
    @C_n_r.setter
    def C_n_r(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def C_prop(self) -> float:
        """
        propeller thrust coefficient [-]
        """
    @C_prop.setter
    def C_prop(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def Jx(self) -> float:
        """
        roll moment of inertia [kg m^2]
        """
    @Jx.setter
    def Jx(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def Jxz(self) -> float:
        """
        product of inertia [kg m^2]
        """
    @Jxz.setter
    def Jxz(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def Jy(self) -> float:
        """
        pitch moment of inertia [kg m^2]
        """
    @Jy.setter
    def Jy(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def Jz(self) -> float:
        """
        yaw moment of inertia [kg m^2]
        """
    @Jz.setter
    def Jz(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def M(self) -> float:
        """
        stall blending sharpness [-]
        """
    @M.setter
    def M(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def S(self) -> float:
        """
        wing area [m^2]
        """
    @S.setter
    def S(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def S_prop(self) -> float:
        """
        propeller disc area [m^2]
        """
    @S_prop.setter
    def S_prop(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def T_aileron(self) -> float:
        """
        aileron lag time constant [s]
        """
    @T_aileron.setter
    def T_aileron(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def T_elevator(self) -> float:
        """
        elevator lag time constant [s]
        """
    @T_elevator.setter
    def T_elevator(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def T_rudder(self) -> float:
        """
        rudder lag time constant [s]
        """
    @T_rudder.setter
    def T_rudder(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def T_throttle(self) -> float:
        """
        throttle lag time constant [s]
        """
    @T_throttle.setter
    def T_throttle(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def aileron_max(self) -> float:
        """
        aileron deflection limit, symmetric [rad]
        """
    @aileron_max.setter
    def aileron_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha0(self) -> float:
        """
        stall angle of attack [rad]
        """
    @alpha0.setter
    def alpha0(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b(self) -> float:
        """
        wing span [m]
        """
    @b.setter
    def b(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def c(self) -> float:
        """
        mean aerodynamic chord [m]
        """
    @c.setter
    def c(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def e(self) -> float:
        """
        Oswald efficiency [-]
        """
    @e.setter
    def e(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def elevator_max(self) -> float:
        """
        elevator deflection limit, symmetric [rad]
        """
    @elevator_max.setter
    def elevator_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def epsilon(self) -> float:
        """
        informational (unused by the model)
        """
    @epsilon.setter
    def epsilon(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k_motor(self) -> float:
        """
        motor constant: exit speed at full throttle [m/s]
        """
    @k_motor.setter
    def k_motor(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mass(self) -> float:
        """
        mass [kg]
        """
    @mass.setter
    def mass(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rudder_max(self) -> float:
        """
        rudder deflection limit, symmetric [rad]
        """
    @rudder_max.setter
    def rudder_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def throttle_max(self) -> float:
        """
        highest throttle [-]
        """
    @throttle_max.setter
    def throttle_max(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def throttle_min(self) -> float:
        """
        lowest throttle [-]
        """
    @throttle_min.setter
    def throttle_min(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ModelOptions:
    aerodynamics: bool
    clip_commands: bool
    gravity: bool
    thrust: bool
    def __init__(self) -> None:
        ...
class TrimError(ValueError):
    pass
class TrimPoint:
    """
    Straight-flight trim (SI units, radians).
    """
    def __init__(self) -> None:
        ...
    def controls(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        """
        Actuator commands (elevator, aileron, rudder, throttle).
        """
    def state(self, heading: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[16, 1]"]:
        """
        16-element 6-DOF state at the trim, position (0, 0, -altitude).
        """
    @property
    def aileron(self) -> float:
        ...
    @aileron.setter
    def aileron(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def airspeed(self) -> float:
        ...
    @airspeed.setter
    def airspeed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha(self) -> float:
        ...
    @alpha.setter
    def alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def altitude(self) -> float:
        ...
    @altitude.setter
    def altitude(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def beta(self) -> float:
        ...
    @beta.setter
    def beta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def elevator(self) -> float:
        ...
    @elevator.setter
    def elevator(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def flight_path_angle(self) -> float:
        ...
    @flight_path_angle.setter
    def flight_path_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def iterations(self) -> int:
        ...
    @iterations.setter
    def iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def residual(self) -> float:
        ...
    @residual.setter
    def residual(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rudder(self) -> float:
        ...
    @rudder.setter
    def rudder(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def theta(self) -> float:
        ...
    @theta.setter
    def theta(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def throttle(self) -> float:
        ...
    @throttle.setter
    def throttle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class DiffMethod:
    """
    Members:
    
      five_point
    
      central
    """
    __members__: typing.ClassVar[dict[str, DiffMethod]]
    central: typing.ClassVar[DiffMethod]
    five_point: typing.ClassVar[DiffMethod]
    @typing.overload
    def __eq__(self, other: DiffMethod) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: DiffMethod) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class LinearModelData:
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[13, 13]"]:
        ...
    @property
    def A_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[7, 7]"]:
        ...
    @property
    def A_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
        ...
    @property
    def B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[13, 4]"]:
        ...
    @property
    def B_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[7, 2]"]:
        ...
    @property
    def B_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 2]"]:
        ...
    @property
    def C_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[1, 7]"]:
        ...
    @property
    def C_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 6]"]:
        ...
    @property
    def max_cross_coupling(self) -> float:
        ...
class ControllabilityError(ValueError):
    pass
class ControllabilityReport:
    """
    Controllability of (A, B) from an orthogonal staircase reduction of the pair normalized by its Frobenius norms. tolerance is relative to those norms; rank is the dimension of the controllable subspace; uncontrollable_modes are the eigenvalues of the unreachable block (the values where the PBH test fails).
    """
    def __repr__(self) -> str:
        ...
    @property
    def controllable(self) -> bool:
        ...
    @property
    def n(self) -> int:
        ...
    @property
    def rank(self) -> int:
        ...
    @property
    def tolerance(self) -> float:
        ...
    @property
    def uncontrollable_modes(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
class ServoConditionReport:
    """
    rank [[A, B], [C, 0]] against the required n + p (A, B, C normalized).
    """
    @property
    def min_singular_value(self) -> float:
        ...
    @property
    def rank(self) -> int:
        ...
    @property
    def required(self) -> int:
        ...
    @property
    def satisfied(self) -> bool:
        ...
    @property
    def tolerance(self) -> float:
        ...
class ServoGainsData:
    @property
    def K_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 8]"]:
        ...
    @property
    def K_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 8]"]:
        ...
    @property
    def method(self) -> str:
        ...
    @property
    def poles_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @property
    def poles_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
class ServoMethod:
    """
    Members:
    
      place
    
      lqr
    
      given
    """
    __members__: typing.ClassVar[dict[str, ServoMethod]]
    given: typing.ClassVar[ServoMethod]
    lqr: typing.ClassVar[ServoMethod]
    place: typing.ClassVar[ServoMethod]
    @typing.overload
    def __eq__(self, other: ServoMethod) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ServoMethod) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ServoDesignSpec:
    """
    An inner-loop design request; empty fields take the defaults.
    """
    method: ServoMethod
    def __init__(self) -> None:
        ...
    @property
    def K_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @K_lat.setter
    def K_lat(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def K_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @K_lon.setter
    def K_lon(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def Q_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @Q_lat.setter
    def Q_lat(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def Q_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @Q_lon.setter
    def Q_lon(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def R_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @R_lat.setter
    def R_lat(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def R_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @R_lon.setter
    def R_lon(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> None:
        ...
    @property
    def poles_lat(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @poles_lat.setter
    def poles_lat(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.complex128, "[m, 1]"]) -> None:
        ...
    @property
    def poles_lon(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @poles_lon.setter
    def poles_lon(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.complex128, "[m, 1]"]) -> None:
        ...
class InnerLoopDesign:
    """
    Trim point, linear model and gains.
    """
    def __copy__(self) -> InnerLoopDesign:
        ...
    def __deepcopy__(self, memo: dict) -> InnerLoopDesign:
        ...
    @property
    def gains(self) -> ServoGainsData:
        ...
    @property
    def linear(self) -> LinearModelData:
        ...
    @property
    def trim(self) -> TrimPoint:
        ...
class TopologyData:
    """
    Weighted digraph; edge j -> i: i hears j.
    """
    @staticmethod
    def from_adjacency(a: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> TopologyData:
        ...
    def __init__(self, n: typing.SupportsInt | typing.SupportsIndex, edges: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]]) -> None:
        """
        edges: (j, i, weight) meaning i hears j
        """
    def adjacency(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def edge_array(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        The edges as an (m, 3) array of (j, i, weight) rows, in the order of edges().
        """
    def edges(self) -> list[tuple[int, int, float]]:
        ...
    def has_spanning_tree(self) -> bool:
        ...
    def laplacian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def reached_from(self, sources: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> list[int]:
        ...
    def scaled(self, factor: typing.SupportsFloat | typing.SupportsIndex) -> TopologyData:
        ...
    def source_components(self) -> list[list[int]]:
        ...
    def spanning_tree_roots(self) -> list[int]:
        ...
    @property
    def n(self) -> int:
        ...
class NoiseModel:
    """
    Members:
    
      white
    
      gauss_markov
    """
    __members__: typing.ClassVar[dict[str, NoiseModel]]
    gauss_markov: typing.ClassVar[NoiseModel]
    white: typing.ClassVar[NoiseModel]
    @typing.overload
    def __eq__(self, other: NoiseModel) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: NoiseModel) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TurbulenceModel:
    """
    Members:
    
      none
    
      dryden
    """
    __members__: typing.ClassVar[dict[str, TurbulenceModel]]
    dryden: typing.ClassVar[TurbulenceModel]
    none: typing.ClassVar[TurbulenceModel]
    @typing.overload
    def __eq__(self, other: TurbulenceModel) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TurbulenceModel) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TurbulenceIntensity:
    """
    Members:
    
      explicit
    
      light
    
      moderate
    """
    __members__: typing.ClassVar[dict[str, TurbulenceIntensity]]
    explicit: typing.ClassVar[TurbulenceIntensity]
    light: typing.ClassVar[TurbulenceIntensity]
    moderate: typing.ClassVar[TurbulenceIntensity]
    @typing.overload
    def __eq__(self, other: TurbulenceIntensity) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TurbulenceIntensity) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class TurbulenceCorrelation:
    """
    Members:
    
      independent
    
      common
    
      frozen
    """
    __members__: typing.ClassVar[dict[str, TurbulenceCorrelation]]
    common: typing.ClassVar[TurbulenceCorrelation]
    frozen: typing.ClassVar[TurbulenceCorrelation]
    independent: typing.ClassVar[TurbulenceCorrelation]
    @typing.overload
    def __eq__(self, other: TurbulenceCorrelation) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TurbulenceCorrelation) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class LossModel:
    """
    Members:
    
      bernoulli
    
      gilbert_elliott
    """
    __members__: typing.ClassVar[dict[str, LossModel]]
    bernoulli: typing.ClassVar[LossModel]
    gilbert_elliott: typing.ClassVar[LossModel]
    @typing.overload
    def __eq__(self, other: LossModel) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: LossModel) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class OnLoss:
    """
    Members:
    
      hold
    
      drop
    """
    __members__: typing.ClassVar[dict[str, OnLoss]]
    drop: typing.ClassVar[OnLoss]
    hold: typing.ClassVar[OnLoss]
    @typing.overload
    def __eq__(self, other: OnLoss) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: OnLoss) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Placement:
    """
    Members:
    
      transmitted
    
      all
    """
    __members__: typing.ClassVar[dict[str, Placement]]
    all: typing.ClassVar[Placement]
    transmitted: typing.ClassVar[Placement]
    @typing.overload
    def __eq__(self, other: Placement) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Placement) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class EventKind:
    """
    Members:
    
      link_down
    
      link_up
    
      uav_lost
    
      set_offsets
    
      set_gamma
    """
    __members__: typing.ClassVar[dict[str, EventKind]]
    link_down: typing.ClassVar[EventKind]
    link_up: typing.ClassVar[EventKind]
    set_gamma: typing.ClassVar[EventKind]
    set_offsets: typing.ClassVar[EventKind]
    uav_lost: typing.ClassVar[EventKind]
    @typing.overload
    def __eq__(self, other: EventKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: EventKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class NoiseSpec:
    model: NoiseModel
    def __init__(self) -> None:
        ...
    @property
    def bias(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
        ...
    @bias.setter
    def bias(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, n]"]) -> None:
        ...
    @property
    def common_fraction(self) -> float:
        ...
    @common_fraction.setter
    def common_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def correlation_time(self) -> float:
        ...
    @correlation_time.setter
    def correlation_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_std(self) -> float:
        ...
    @position_std.setter
    def position_std(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def velocity_std(self) -> float:
        ...
    @velocity_std.setter
    def velocity_std(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GustSpec:
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, start: typing.SupportsFloat | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex, amplitude: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def amplitude(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @amplitude.setter
    def amplitude(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start(self) -> float:
        ...
    @start.setter
    def start(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class WindSpec:
    def __init__(self) -> None:
        ...
    @property
    def gusts(self) -> list[GustSpec]:
        ...
    @gusts.setter
    def gusts(self, arg0: collections.abc.Sequence[GustSpec]) -> None:
        ...
    @property
    def steady(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @steady.setter
    def steady(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class TurbulenceSpec:
    correlation: TurbulenceCorrelation
    intensity: TurbulenceIntensity
    model: TurbulenceModel
    def __init__(self) -> None:
        ...
    @property
    def airspeed(self) -> float:
        ...
    @airspeed.setter
    def airspeed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def altitude(self) -> float:
        ...
    @altitude.setter
    def altitude(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def length(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @length.setter
    def length(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def sigma(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @sigma.setter
    def sigma(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class LinkOverride:
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, sender: typing.SupportsInt | typing.SupportsIndex, receiver: typing.SupportsInt | typing.SupportsIndex, delay: typing.SupportsFloat | typing.SupportsIndex | None = None, loss: typing.SupportsFloat | typing.SupportsIndex | None = None) -> None:
        ...
    @property
    def delay(self) -> float | None:
        ...
    @delay.setter
    def delay(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def loss(self) -> float | None:
        ...
    @loss.setter
    def loss(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def receiver(self) -> int:
        ...
    @receiver.setter
    def receiver(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sender(self) -> int:
        ...
    @sender.setter
    def sender(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class CommSpec:
    extrapolate: bool
    loss_model: LossModel
    on_loss: OnLoss
    placement: Placement
    def __init__(self) -> None:
        ...
    @property
    def delay(self) -> float:
        ...
    @delay.setter
    def delay(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def jitter(self) -> float:
        ...
    @jitter.setter
    def jitter(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def links(self) -> list[LinkOverride]:
        ...
    @links.setter
    def links(self, arg0: collections.abc.Sequence[LinkOverride]) -> None:
        ...
    @property
    def loss(self) -> float:
        ...
    @loss.setter
    def loss(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def loss_bad(self) -> float:
        ...
    @loss_bad.setter
    def loss_bad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_age(self) -> float | None:
        ...
    @max_age.setter
    def max_age(self, arg0: typing.SupportsFloat | typing.SupportsIndex | None) -> None:
        ...
    @property
    def p_bad_to_good(self) -> float:
        ...
    @p_bad_to_good.setter
    def p_bad_to_good(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def p_good_to_bad(self) -> float:
        ...
    @p_good_to_bad.setter
    def p_good_to_bad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        ...
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def range(self) -> float:
        ...
    @range.setter
    def range(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class EventSpec:
    kind: EventKind
    def __init__(self) -> None:
        ...
    @property
    def edges(self) -> list[tuple[int, int]]:
        ...
    @edges.setter
    def edges(self, arg0: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]]) -> None:
        ...
    @property
    def gamma(self) -> float:
        ...
    @gamma.setter
    def gamma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def offsets(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
        ...
    @offsets.setter
    def offsets(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, n]"]) -> None:
        ...
    @property
    def time(self) -> float:
        ...
    @time.setter
    def time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def transition(self) -> float:
        ...
    @transition.setter
    def transition(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def uav(self) -> int:
        ...
    @uav.setter
    def uav(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class EventCut:
    @property
    def event(self) -> int:
        ...
    @property
    def uavs(self) -> list[int]:
        ...
class SimPlant:
    """
    Members:
    
      linear
    
      nonlinear
    
      point_mass
    """
    __members__: typing.ClassVar[dict[str, SimPlant]]
    linear: typing.ClassVar[SimPlant]
    nonlinear: typing.ClassVar[SimPlant]
    point_mass: typing.ClassVar[SimPlant]
    @typing.overload
    def __eq__(self, other: SimPlant) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SimPlant) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Conversion:
    """
    Members:
    
      kinematic
    
      integrated
    """
    __members__: typing.ClassVar[dict[str, Conversion]]
    integrated: typing.ClassVar[Conversion]
    kinematic: typing.ClassVar[Conversion]
    @typing.overload
    def __eq__(self, other: Conversion) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Conversion) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SyncMode:
    """
    Members:
    
      off
    
      estimator
    
      acceleration
    """
    __members__: typing.ClassVar[dict[str, SyncMode]]
    acceleration: typing.ClassVar[SyncMode]
    estimator: typing.ClassVar[SyncMode]
    off: typing.ClassVar[SyncMode]
    @typing.overload
    def __eq__(self, other: SyncMode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SyncMode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class FormationFrame:
    """
    Members:
    
      ground
    
      velocity
    
      leader
    """
    __members__: typing.ClassVar[dict[str, FormationFrame]]
    ground: typing.ClassVar[FormationFrame]
    leader: typing.ClassVar[FormationFrame]
    velocity: typing.ClassVar[FormationFrame]
    @typing.overload
    def __eq__(self, other: FormationFrame) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: FormationFrame) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SegmentKind:
    """
    Members:
    
      straight
    
      turn
    
      climb
    
      speed
    """
    __members__: typing.ClassVar[dict[str, SegmentKind]]
    climb: typing.ClassVar[SegmentKind]
    speed: typing.ClassVar[SegmentKind]
    straight: typing.ClassVar[SegmentKind]
    turn: typing.ClassVar[SegmentKind]
    @typing.overload
    def __eq__(self, other: SegmentKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SegmentKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class LeaderSegment:
    kind: SegmentKind
    def __init__(self) -> None:
        ...
    @property
    def accel(self) -> float:
        ...
    @accel.setter
    def accel(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration(self) -> float:
        ...
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rate(self) -> float:
        ...
    @rate.setter
    def rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def target(self) -> float:
        ...
    @target.setter
    def target(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LeaderPath:
    """
    The virtual leader's planned path (docs/missions.md).
    """
    def __init__(self, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], segments: collections.abc.Sequence[LeaderSegment], needs_course: bool = False) -> None:
        ...
    def at(self, t: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> dict:
        """
        The leader at the times t: a dict of (N, 3) and (N) arrays.
        """
    @property
    def end_time(self) -> float:
        ...
class AvoidanceSpec:
    def __init__(self) -> None:
        ...
    @property
    def gain(self) -> float:
        ...
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class UavInit:
    def __init__(self) -> None:
        ...
    @property
    def airspeed(self) -> float:
        ...
    @airspeed.setter
    def airspeed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def course(self) -> float:
        ...
    @course.setter
    def course(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def flight_path_angle(self) -> float:
        ...
    @flight_path_angle.setter
    def flight_path_angle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @position.setter
    def position(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class InnerLoopSpec:
    """
    What the inner loop is designed from.
    """
    airframe: AirframeParams
    anti_windup: bool
    design: ServoDesignSpec
    saturation: bool
    def __init__(self) -> None:
        ...
    @property
    def trim_airspeed(self) -> float:
        ...
    @trim_airspeed.setter
    def trim_airspeed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def trim_altitude(self) -> float:
        ...
    @trim_altitude.setter
    def trim_altitude(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ServoConfig:
    """
    The control law's configuration (from the design).
    """
    anti_windup: bool
    params: AirframeParams
    saturation: bool
    def __init__(self) -> None:
        ...
    @property
    def gains(self) -> ServoGainsData:
        ...
    @property
    def trim(self) -> TrimPoint:
        ...
class ScenarioSpec:
    """
    Validated run parameters (see uavform.Scenario).
    """
    avoidance: AvoidanceSpec
    comm: CommSpec
    conversion: Conversion
    frame: FormationFrame
    inner_loop: InnerLoopSpec
    linear: LinearModelData
    noise: NoiseSpec
    plant: SimPlant
    reference_anti_windup: bool
    servo: ServoConfig
    topology: TopologyData
    turbulence: TurbulenceSpec
    wind: WindSpec
    def __init__(self) -> None:
        ...
    def design_inner_loop(self) -> None:
        """
        Design the inner loop inner_loop asks for and set servo and linear from it.
        """
    def set_inner_loop(self, design: InnerLoopDesign) -> None:
        """
        Set servo and linear from a design made from inner_loop.
        """
    def set_leader(self, position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], weights: collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], trajectory: collections.abc.Sequence[LeaderSegment] = [], feedforward: bool = False) -> None:
        ...
    def set_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex, arg1: typing.SupportsFloat | typing.SupportsIndex, arg2: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, n]"]) -> None:
        ...
    def set_sync(self, arg0: SyncMode, arg1: typing.SupportsFloat | typing.SupportsIndex, arg2: typing.SupportsFloat | typing.SupportsIndex, arg3: typing.SupportsFloat | typing.SupportsIndex, arg4: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def validate(self) -> None:
        """
        Check every range, shape and consistency rule; raises ConfigError naming the key path.
        """
    @property
    def bank_max(self) -> float:
        ...
    @bank_max.setter
    def bank_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dt(self) -> float:
        ...
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration(self) -> float:
        ...
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def events(self) -> list[EventSpec]:
        ...
    @events.setter
    def events(self, arg0: collections.abc.Sequence[EventSpec]) -> None:
        ...
    @property
    def flight_path_max(self) -> float:
        ...
    @flight_path_max.setter
    def flight_path_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gamma(self) -> float:
        ...
    @gamma.setter
    def gamma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_slot_error(self) -> float:
        ...
    @max_slot_error.setter
    def max_slot_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def offsets(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
        ...
    @offsets.setter
    def offsets(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, n]"]) -> None:
        ...
    @property
    def record_every(self) -> int:
        ...
    @record_every.setter
    def record_every(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def settle_threshold(self) -> float:
        ...
    @settle_threshold.setter
    def settle_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def speed_max(self) -> float:
        ...
    @speed_max.setter
    def speed_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def speed_min(self) -> float:
        ...
    @speed_min.setter
    def speed_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def substeps(self) -> int:
        ...
    @substeps.setter
    def substeps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sync_c(self) -> float:
        ...
    @property
    def sync_d(self) -> float:
        ...
    @property
    def sync_mode(self) -> SyncMode:
        ...
    @property
    def uavs(self) -> list[UavInit]:
        ...
    @uavs.setter
    def uavs(self, arg0: collections.abc.Sequence[UavInit]) -> None:
        ...
class Simulation:
    """
    One run that steps (GIL released inside a step).
    """
    def __init__(self, spec: ScenarioSpec, seed: typing.SupportsInt | typing.SupportsIndex = 0, run: typing.SupportsInt | typing.SupportsIndex = 0, max_output_bytes: typing.SupportsInt | typing.SupportsIndex | None = None, threads: typing.SupportsInt | typing.SupportsIndex = 1, stream_records: typing.SupportsInt | typing.SupportsIndex = 0, sink: collections.abc.Callable | None = None) -> None:
        """
        With `sink`, the run streams: sink(chunk) gets the output (a dict as take_result's) whenever its per-UAV series hold `stream_records` records and another is due.
        """
    def fly_consensus_law(self) -> None:
        """
        Fly the C++ ConsensusLaw (the paper's law on the observation) from outside the loop.
        """
    def observation(self) -> dict:
        """
        What a guidance law sees now (copies).
        """
    def reset(self, spec: ScenarioSpec, seed: typing.SupportsInt | typing.SupportsIndex = 0, run: typing.SupportsInt | typing.SupportsIndex = 0, max_output_bytes: typing.SupportsInt | typing.SupportsIndex | None = None) -> None:
        """
        Start again as run `run` of `seed` on `spec`, reusing the workspace (the UAVs, the messages, the thread team; the output buffers when they were not taken).
        """
    def result(self) -> dict:
        """
        A copy of what has been recorded so far.
        """
    def run(self) -> None:
        """
        Step to the end.
        """
    def set_guidance(self, law: collections.abc.Callable | None) -> None:
        """
        Fly law(observation dict) -> (n, 3) accelerations in place of the built-in guidance from the next step on; None: the built-in law.
        """
    def state(self) -> dict:
        """
        The fleet's state now (copies).
        """
    def step(self, k: typing.SupportsInt | typing.SupportsIndex = 1) -> bool:
        """
        Advance k steps; False once the run has finished.
        """
    def take_result(self) -> dict:
        """
        The output itself (no copy); ends the run.
        """
    @property
    def finished(self) -> bool:
        ...
    @property
    def steps_done(self) -> int:
        ...
    @property
    def threads(self) -> int:
        ...
    @property
    def time(self) -> float:
        ...
    @property
    def total_steps(self) -> int:
        ...
class StabilityMethod:
    """
    Members:
    
      decomposed
    
      direct
    """
    __members__: typing.ClassVar[dict[str, StabilityMethod]]
    decomposed: typing.ClassVar[StabilityMethod]
    direct: typing.ClassVar[StabilityMethod]
    @typing.overload
    def __eq__(self, other: StabilityMethod) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: StabilityMethod) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class UavLinearization:
    """
    One UAV's linearized closed loop (see docs/stability.md).
    """
    def M(self, gamma: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        M(γ) = M0 + γ M1
        """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def B_a(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def B_e(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def C_g(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def C_p(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def C_v(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def G(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @property
    def H(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @property
    def K_u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M1(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def course(self) -> float:
        ...
    @property
    def gamma(self) -> float:
        ...
    @property
    def position_offset(self) -> int:
        ...
    @property
    def reference_offset(self) -> int:
        ...
    @property
    def rigid_basis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def state_names(self) -> list[str]:
        ...
class SampledLinearization:
    """
    The simulator's sampled loop x+ = F x + B_a a + B_e e.
    """
    def M(self, gamma: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def B_a(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def B_e(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def F(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M0(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M1(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def dt(self) -> float:
        ...
class LaplacianSpectrum:
    @property
    def eigenvalues(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @property
    def source_components(self) -> list[list[int]]:
        ...
    @property
    def symmetric(self) -> bool:
        ...
    @property
    def zero_count(self) -> int:
        ...
class StabilityResult:
    @property
    def critical_eigenvalue(self) -> complex:
        ...
    @property
    def critical_laplacian_index(self) -> int:
        ...
    @property
    def deflation_residual(self) -> float:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def eigenvalues(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @property
    def has_spanning_tree(self) -> bool:
        ...
    @property
    def laplacian_eigenvalues(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @property
    def laplacian_index(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        ...
    @property
    def laplacian_zero_count(self) -> int:
        ...
    @property
    def marginal(self) -> bool:
        ...
    @property
    def max_real_part(self) -> float:
        ...
    @property
    def method(self) -> StabilityMethod:
        ...
    @property
    def reason(self) -> str:
        ...
    @property
    def rigid_motion_eigenvalues(self) -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
        ...
    @property
    def sampled(self) -> bool:
        ...
    @property
    def spanning_tree_roots(self) -> list[int]:
        ...
    @property
    def spectral_radius(self) -> float:
        ...
    @property
    def stable(self) -> bool:
        ...
    @property
    def states_per_uav(self) -> int:
        ...
    @property
    def tolerance(self) -> float:
        ...
class BatchControl:
    """
    Cancellation flag and progress counter shared with a running batch.
    """
    def __init__(self) -> None:
        ...
    def cancel(self) -> None:
        """
        Ask the batch to stop before its next run (safe from any thread).
        """
    @property
    def cancelled(self) -> bool:
        ...
    @property
    def completed(self) -> int:
        """
        Runs finished so far.
        """
class NotStableError(ValueError):
    pass
class NoiseCovarianceMethod:
    """
    Members:
    
      auto
    
      dense
    
      decomposed
    """
    __members__: typing.ClassVar[dict[str, NoiseCovarianceMethod]]
    auto: typing.ClassVar[NoiseCovarianceMethod]
    decomposed: typing.ClassVar[NoiseCovarianceMethod]
    dense: typing.ClassVar[NoiseCovarianceMethod]
    @typing.overload
    def __eq__(self, other: NoiseCovarianceMethod) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: NoiseCovarianceMethod) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class NoiseCovariance:
    """
    Steady-state slot-error covariance (noise_covariance.hpp).
    """
    @property
    def course(self) -> float:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def method(self) -> NoiseCovarianceMethod:
        ...
    @property
    def residual(self) -> float:
        ...
    @property
    def slot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def spectral_radius(self) -> float:
        ...
    @property
    def states(self) -> int:
        ...
    @property
    def uav(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class NoiseLoopParts:
    """
    One UAV's share of the sampled noise loop (noise_covariance.hpp).
    """
    @property
    def C_p(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def F(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def M_leader(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def common(self) -> bool:
        ...
    @property
    def common_weight(self) -> float:
        ...
    @property
    def coupled(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def drive(self) -> float:
        ...
    @property
    def indep_weight(self) -> float:
        ...
    @property
    def leader(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def local(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def phi(self) -> float:
        ...
    @property
    def position_std(self) -> float:
        ...
    @property
    def rigid_basis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def shaped(self) -> bool:
        ...
    @property
    def velocity_std(self) -> float:
        ...
def _set_config_error(arg0: typing.Any) -> None:
    """
    Register the exception class SpecError is raised as (called by uavform.errors).
    """
def aero_state_derivative(params: AirframeParams, z: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[13, 1]"], controls: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], altitude: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[13, 1]"]:
    """
    d/dt of z = [V, alpha, beta, phi, theta, psi, p, q, r, de, da, dr, dt].
    """
def airframe_fields() -> list[tuple[str, str, str]]:
    """
    (name, group, description) of every airframe parameter, in declaration order.
    """
def analyze_stability(spec: ScenarioSpec, method: StabilityMethod = ..., course: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, sampled: bool = False, lapack: bool = True) -> StabilityResult:
    """
    lapack: large dense eigenproblems through numpy's LAPACK (else Eigen).
    """
def augmented_pairs(linear_model: LinearModelData) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 8]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 8]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[8, 2]"]]:
    """
    (A_lon_aug, B_lon_aug, A_lat_aug, B_lat_aug) of Eq. (17).
    """
def available_memory_bytes() -> int:
    """
    Memory the system can still hand out (MemAvailable).
    """
def check_servo_design(linear_model: LinearModelData) -> None:
    ...
def consensus_condition(topology: TopologyData) -> float:
    ...
def consensus_state(spec: ScenarioSpec) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    (V, γ, χ) predicted by the linear analysis (Laplacian left null vector).
    """
def controllability_report(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> ControllabilityReport:
    ...
def critical_gamma(spec: ScenarioSpec, low: typing.SupportsFloat | typing.SupportsIndex, high: typing.SupportsFloat | typing.SupportsIndex, samples: typing.SupportsInt | typing.SupportsIndex = 201, xtol: typing.SupportsFloat | typing.SupportsIndex = 1e-06, course: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, sampled: bool = False) -> float | None:
    ...
def critical_leader_gain(spec: ScenarioSpec, high: typing.SupportsFloat | typing.SupportsIndex, samples: typing.SupportsInt | typing.SupportsIndex = 201, xtol: typing.SupportsFloat | typing.SupportsIndex = 1e-06, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, sampled: bool = False) -> float | None:
    ...
def cut_off_after_events(topology: TopologyData, events: collections.abc.Sequence[EventSpec], pinned: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> list[EventCut]:
    """
    Per event after which the flying UAVs have no directed spanning tree: its index and the UAVs cut off (docs/network.md).
    """
def default_poles_lat() -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
    ...
def default_poles_lon() -> typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]:
    ...
def derivative(params: AirframeParams, state: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[16, 1]"], controls: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], options: ModelOptions = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[16, 1]"]:
    """
    Time derivative of the 16-element 6-DOF state under actuator commands.
    """
def design_inner_loop(params: AirframeParams, airspeed: typing.SupportsFloat | typing.SupportsIndex, altitude: typing.SupportsFloat | typing.SupportsIndex, request: ServoDesignSpec) -> InnerLoopDesign:
    """
    Trim, linearization and gains in one call; errors name the scenario key.
    """
def design_servo_lqr(linear_model: LinearModelData, Q_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], R_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], Q_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], R_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> ServoGainsData:
    ...
def design_servo_place(linear_model: LinearModelData, poles_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.complex128, "[m, 1]"], poles_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.complex128, "[m, 1]"]) -> ServoGainsData:
    ...
def dryden_parameters(intensity: TurbulenceIntensity, altitude: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
    """
    (sigma, length) of the Dryden model, each (u, v, w) [m/s], [m]: the light or moderate table at altitude [m], linear between 50 m and 600 m, the end values outside (docs/wind.md).
    """
def effective_max_age(comm: CommSpec, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The age [s] beyond which a receiver forgets a link: comm.max_age, or when it is None the automatic one of docs/network.md.
    """
def estimator_gains(pole1: typing.SupportsFloat | typing.SupportsIndex, pole2: typing.SupportsFloat | typing.SupportsIndex) -> tuple[float, float]:
    ...
def fly_open_loop(params: AirframeParams, x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[16, 1]"], u_trim: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 1]"], offsets: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 4]", "flags.c_contiguous"], dt: typing.SupportsFloat | typing.SupportsIndex, substeps: typing.SupportsInt | typing.SupportsIndex = 1, options: ModelOptions = ...) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 16]"], bool, float | None, str]:
    """
    Integrate one aircraft under held commands; returns (states, diverged, diverged_at, reason).
    """
def formation_matrix(spec: ScenarioSpec, course: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    A_all = I ⊗ A − L ⊗ M(γ) (dense).
    """
def is_controllable(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> bool:
    ...
def isa_density(altitude: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    ISA air density [kg/m^3].
    """
def laplacian_spectrum(topology: TopologyData, lapack: bool = True) -> LaplacianSpectrum:
    ...
def linear_model(A_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 6]"], B_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[6, 2]"], C_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 6]"], A_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[7, 7]"], B_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[7, 2]"], C_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[1, 7]"]) -> LinearModelData:
    """
    Build the C++ linear model from the channel matrices.
    """
def linearize(params: AirframeParams, trim_point: TrimPoint, method: DiffMethod = ..., step: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> LinearModelData:
    ...
def linearize_uav(spec: ScenarioSpec, course: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> UavLinearization:
    ...
def lqr(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"], typing.Annotated[numpy.typing.NDArray[numpy.complex128], "[m, 1]"]]:
    """
    (K, S, E): continuous-time LQR, A^T S + S A - S B R^-1 B^T S + Q = 0, K = R^-1 B^T S.
    """
def noise_covariance(spec: ScenarioSpec, course: typing.SupportsFloat | typing.SupportsIndex = 0.0, method: NoiseCovarianceMethod = ..., joint: bool = True, max_iterations: typing.SupportsInt | typing.SupportsIndex = 100) -> NoiseCovariance:
    ...
def noise_loop_parts(spec: ScenarioSpec, course: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> NoiseLoopParts:
    """
    One UAV's share of the sampled noise loop at `course`.
    """
def output_bytes(spec: ScenarioSpec) -> int:
    """
    Bytes of the recorded series of one run of `spec`.
    """
def paper_uav() -> AirframeParams:
    """
    The built-in paper UAV parameter set (docs/airframe.md).
    """
def place(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], poles: typing.Annotated[numpy.typing.ArrayLike, numpy.complex128, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Gain K (m x n) with eig(A - B K) = poles, robust eigenstructure assignment.
    """
def run_batch(specs: collections.abc.Sequence[ScenarioSpec], seed: typing.SupportsInt | typing.SupportsIndex, first_run: typing.SupportsInt | typing.SupportsIndex, count: typing.SupportsInt | typing.SupportsIndex, workers: typing.SupportsInt | typing.SupportsIndex = 0, series_stride: typing.SupportsInt | typing.SupportsIndex = 0, control: BatchControl | None = None) -> dict:
    """
    Runs first_run .. first_run + count - 1 of every spec on `workers` threads (0: one per hardware thread) with the GIL released; returns a dict of per-run metrics, arrays of shape (variants, count, ...). Status: 0 ok, 1 diverged, -1 not run (cancelled).
    """
def sample_uav(spec: ScenarioSpec, course: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> SampledLinearization:
    ...
def servo_condition(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> bool:
    """
    rank [[A, B], [C, 0]] == n + p (no transmission zero at the origin).
    """
def servo_condition_report(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], C: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> ServoConditionReport:
    ...
def servo_step_response(params: AirframeParams, trim_point: TrimPoint, linear_model: LinearModelData, K_lon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 8]"], K_lat: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 8]"], nonlinear: bool, airspeed_step: typing.SupportsFloat | typing.SupportsIndex, flight_path_step: typing.SupportsFloat | typing.SupportsIndex, course_step: typing.SupportsFloat | typing.SupportsIndex, duration: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, saturation: bool, anti_windup: bool) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 13]"], bool, float, str]:
    """
    One UAV under the inner loop after reference steps; returns (series, diverged, diverged_at, reason).
    """
def simulate(spec: ScenarioSpec, seed: typing.SupportsInt | typing.SupportsIndex = 0, run: typing.SupportsInt | typing.SupportsIndex = 0, max_output_bytes: typing.SupportsInt | typing.SupportsIndex | None = None, threads: typing.SupportsInt | typing.SupportsIndex = 1) -> dict:
    """
    Run one simulation (GIL released); returns a dict of arrays and metrics.
    """
def stability_margins(spec: ScenarioSpec, gammas: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], scales: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], course: typing.SupportsFloat | typing.SupportsIndex = 0.0, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-09, sampled: bool = False) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Margins, rows = gammas, columns = weight scales.
    """
def stream_normals(seed: typing.SupportsInt | typing.SupportsIndex, run: typing.SupportsInt | typing.SupportsIndex, uav: typing.SupportsInt | typing.SupportsIndex, count: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    The first `count` normals of the noise stream of (seed, run, uav).
    """
def sync_default_gains(mode: SyncMode) -> tuple[float, float]:
    """
    (K3, K4) a scenario uses when it does not set them.
    """
def trim(params: AirframeParams, airspeed: typing.SupportsFloat | typing.SupportsIndex, altitude: typing.SupportsFloat | typing.SupportsIndex, flight_path_angle: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> TrimPoint:
    ...
def trim_residual(params: AirframeParams, trim_point: TrimPoint) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    ...
CONTROL_NAMES: tuple = ('elevator', 'aileron', 'rudder', 'throttle')
MAX_AGE_MISS_PROBABILITY: float = 1e-09
MAX_STEPS: float = 2147483647.0
MAX_SUBSTEPS: int = 1000
RIGID_MOTION_COUNT: int = 6
STATE_NAMES: tuple = ('north', 'east', 'down', 'u', 'v', 'w', 'roll', 'pitch', 'heading', 'p', 'q', 'r', 'elevator', 'aileron', 'rudder', 'throttle')
__version__: str = '0.1.0'
