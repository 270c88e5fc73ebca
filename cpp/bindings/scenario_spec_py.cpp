// Bindings for scenario_spec.hpp: the enums and the parameter structs of a scenario, their
// validation, and the translation of SpecError into the Python package's ConfigError.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/scenario_spec.hpp"

namespace py = pybind11;

namespace uavform::bindings {
namespace {

// The Python class SpecError becomes (uavform.errors.ConfigError, registered by that module
// at import). Leaked on purpose: it must outlive the module during interpreter shutdown.
py::object& config_error_type() {
  static auto* type = new py::object();
  return *type;
}

void translate_spec_error(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const SpecError& e) {
    const py::object& type = config_error_type();
    if (!type) {
      PyErr_SetString(PyExc_ValueError, e.what());
      return;
    }
    try {
      const py::object exc = type(e.what(), py::arg("path") = e.path());
      PyErr_SetObject(type.ptr(), exc.ptr());
    } catch (py::error_already_set& err) {
      err.restore();
    }
  }
}

}  // namespace

void bind_scenario_spec(py::module_& m) {
  m.def(
      "_set_config_error", [](py::object type) { config_error_type() = std::move(type); },
      "Register the exception class SpecError is raised as (called by uavform.errors).");
  py::register_exception_translator(&translate_spec_error);
  m.attr("MAX_SUBSTEPS") = kMaxSubsteps;
  m.attr("MAX_STEPS") = kMaxSteps;

  py::enum_<SimPlant>(m, "SimPlant")
      .value("linear", SimPlant::kLinear)
      .value("nonlinear", SimPlant::kNonlinear)
      .value("point_mass", SimPlant::kPointMass);
  py::enum_<Conversion>(m, "Conversion")
      .value("kinematic", Conversion::kKinematic)
      .value("integrated", Conversion::kIntegrated);
  py::enum_<SyncMode>(m, "SyncMode")
      .value("off", SyncMode::kOff)
      .value("estimator", SyncMode::kEstimator)
      .value("acceleration", SyncMode::kAcceleration);
  py::enum_<FormationFrame>(m, "FormationFrame")
      .value("ground", FormationFrame::kGround)
      .value("velocity", FormationFrame::kVelocity)
      .value("leader", FormationFrame::kLeader);
  py::enum_<SegmentKind>(m, "SegmentKind")
      .value("straight", SegmentKind::kStraight)
      .value("turn", SegmentKind::kTurn)
      .value("climb", SegmentKind::kClimb)
      .value("speed", SegmentKind::kSpeed);
  py::class_<LeaderSegment>(m, "LeaderSegment")
      .def(py::init<>())
      .def_readwrite("kind", &LeaderSegment::kind)
      .def_readwrite("duration", &LeaderSegment::duration)
      .def_readwrite("rate", &LeaderSegment::rate)
      .def_readwrite("target", &LeaderSegment::target)
      .def_readwrite("accel", &LeaderSegment::accel);
  py::class_<LeaderPath>(m, "LeaderPath", "The virtual leader's planned path (docs/missions.md).")
      .def(py::init<const Eigen::Vector3d&, const Eigen::Vector3d&,
                    const std::vector<LeaderSegment>&, bool>(),
           py::arg("position"), py::arg("velocity"), py::arg("segments"),
           py::arg("needs_course") = false)
      .def_property_readonly("end_time", &LeaderPath::end_time)
      .def(
          "at",
          [](const LeaderPath& p, const Eigen::Ref<const Eigen::VectorXd>& t) {
            const Eigen::Index N = t.size();
            Eigen::MatrixX3d pos(N, 3), vel(N, 3), acc(N, 3);
            Eigen::VectorXd course(N), rate(N);
            for (Eigen::Index k = 0; k < N; ++k) {
              const LeaderState s = p.at(t[k]);
              pos.row(k) = s.position.transpose();
              vel.row(k) = s.velocity.transpose();
              acc.row(k) = s.acceleration.transpose();
              course[k] = s.course;
              rate[k] = s.course_rate;
            }
            py::dict d;
            d["position"] = pos;
            d["velocity"] = vel;
            d["acceleration"] = acc;
            d["course"] = course;
            d["course_rate"] = rate;
            return d;
          },
          py::arg("t"), "The leader at the times t: a dict of (N, 3) and (N) arrays.");
  py::class_<AvoidanceSpec>(m, "AvoidanceSpec")
      .def(py::init<>())
      .def_readwrite("radius", &AvoidanceSpec::radius)
      .def_readwrite("gain", &AvoidanceSpec::gain);
  m.def("sync_default_gains", &sync_default_gains, py::arg("mode"),
        "(K3, K4) a scenario uses when it does not set them.");

  py::class_<UavInit>(m, "UavInit")
      .def(py::init<>())
      .def_readwrite("position", &UavInit::position)
      .def_readwrite("airspeed", &UavInit::airspeed)
      .def_readwrite("flight_path_angle", &UavInit::flight_path_angle)
      .def_readwrite("course", &UavInit::course);

  py::class_<InnerLoopSpec>(m, "InnerLoopSpec", "What the inner loop is designed from.")
      .def(py::init<>())
      .def_readwrite("airframe", &InnerLoopSpec::airframe)
      .def_readwrite("trim_airspeed", &InnerLoopSpec::trim_airspeed)
      .def_readwrite("trim_altitude", &InnerLoopSpec::trim_altitude)
      .def_readwrite("design", &InnerLoopSpec::design)
      .def_readwrite("saturation", &InnerLoopSpec::saturation)
      .def_readwrite("anti_windup", &InnerLoopSpec::anti_windup);

  py::class_<ServoConfig>(m, "ServoConfig", "The control law's configuration (from the design).")
      .def(py::init<>())
      .def_readwrite("params", &ServoConfig::params)
      .def_readonly("trim", &ServoConfig::trim)
      .def_readonly("gains", &ServoConfig::gains)
      .def_readwrite("saturation", &ServoConfig::saturation)
      .def_readwrite("anti_windup", &ServoConfig::anti_windup);

  py::class_<ScenarioSpec>(m, "ScenarioSpec", "Validated run parameters (see uavform.Scenario).")
      .def(py::init<>())
      .def_readwrite("uavs", &ScenarioSpec::uavs)
      .def_readwrite("offsets", &ScenarioSpec::offsets)
      .def_readwrite("frame", &ScenarioSpec::frame)
      .def_readwrite("topology", &ScenarioSpec::topology)
      .def_readwrite("gamma", &ScenarioSpec::gamma)
      .def_readwrite("conversion", &ScenarioSpec::conversion)
      .def_readwrite("speed_min", &ScenarioSpec::speed_min)
      .def_readwrite("speed_max", &ScenarioSpec::speed_max)
      .def_readwrite("flight_path_max", &ScenarioSpec::flight_path_max)
      .def_readwrite("reference_anti_windup", &ScenarioSpec::reference_anti_windup)
      .def(
          "set_leader",
          [](ScenarioSpec& s, const Eigen::Vector3d& p0, const Eigen::Vector3d& v,
             const std::vector<double>& weights, const std::vector<LeaderSegment>& trajectory,
             bool feedforward) {
            s.leader.enabled = true;
            s.leader.position0 = p0;
            s.leader.velocity = v;
            s.leader.weights = weights;
            s.leader.trajectory = trajectory;
            s.leader.feedforward = feedforward;
          },
          py::arg("position"), py::arg("velocity"), py::arg("weights"),
          py::arg("trajectory") = std::vector<LeaderSegment>{}, py::arg("feedforward") = false)
      .def_readwrite("bank_max", &ScenarioSpec::bank_max)
      .def_readwrite("avoidance", &ScenarioSpec::avoidance)
      .def("set_noise",
           [](ScenarioSpec& s, double sp, double sv, const Eigen::Matrix3Xd& bias) {
             s.noise.position_std = sp;
             s.noise.velocity_std = sv;
             s.noise.bias = bias;
           })
      .def("set_sync",
           [](ScenarioSpec& s, SyncMode mode, double c, double d, double K3, double K4) {
             s.sync = SyncSpec{mode, c, d, K3, K4};
           })
      .def_readwrite("plant", &ScenarioSpec::plant)
      .def_readwrite("inner_loop", &ScenarioSpec::inner_loop)
      .def(
          "design_inner_loop", [](ScenarioSpec& s) { design_inner_loop(s); },
          "Design the inner loop inner_loop asks for and set servo and linear from it.")
      .def(
          "set_inner_loop", [](ScenarioSpec& s, const InnerLoopDesign& d) { set_inner_loop(s, d); },
          py::arg("design"), "Set servo and linear from a design made from inner_loop.")
      .def_readwrite("servo", &ScenarioSpec::servo)
      .def_readwrite("linear", &ScenarioSpec::linear)
      .def_readwrite("duration", &ScenarioSpec::duration)
      .def_readwrite("dt", &ScenarioSpec::dt)
      .def_readwrite("substeps", &ScenarioSpec::substeps)
      .def_readwrite("record_every", &ScenarioSpec::record_every)
      .def_readwrite("settle_threshold", &ScenarioSpec::settle_threshold)
      .def_readwrite("max_slot_error", &ScenarioSpec::max_slot_error)
      .def_readwrite("noise", &ScenarioSpec::noise)
      .def_readwrite("wind", &ScenarioSpec::wind)
      .def_readwrite("turbulence", &ScenarioSpec::turbulence)
      .def_readwrite("comm", &ScenarioSpec::comm)
      .def_readwrite("events", &ScenarioSpec::events)
      .def_property_readonly("sync_mode", [](const ScenarioSpec& s) { return s.sync.mode; })
      .def_property_readonly("sync_c", [](const ScenarioSpec& s) { return s.sync.c; })
      .def_property_readonly("sync_d", [](const ScenarioSpec& s) { return s.sync.d; })
      .def(
          "validate", [](const ScenarioSpec& s) { validate(s); },
          "Check every range, shape and consistency rule; raises ConfigError naming the key "
          "path.");
}

}  // namespace uavform::bindings
