// Bindings for simulator.hpp: the scenario specification and one simulation run.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/noise.hpp"
#include "uavform/simulator.hpp"

namespace py = pybind11;

namespace uavform::bindings {

namespace {
// Numpy views of the run's buffers, kept alive by a capsule that owns the output: the
// arrays are handed over without a copy.
py::array view(const double* data, std::vector<py::ssize_t> shape, const py::capsule& owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(double);
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = step;
    step *= shape[k];
  }
  return py::array(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
}
}  // namespace

void bind_simulator(py::module_& m) {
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
      .value("velocity", FormationFrame::kVelocity);

  py::class_<UavInit>(m, "UavInit")
      .def(py::init<>())
      .def_readwrite("position", &UavInit::position)
      .def_readwrite("airspeed", &UavInit::airspeed)
      .def_readwrite("flight_path_angle", &UavInit::flight_path_angle)
      .def_readwrite("course", &UavInit::course);

  py::class_<ServoConfig>(m, "ServoConfig")
      .def(py::init([](const AirframeParams& p, const TrimPoint& t, const ServoGain& K_lon,
                       const ServoGain& K_lat, bool saturation, bool anti_windup) {
             ServoConfig c;
             c.params = p;
             c.trim = t;
             c.gains.K_lon = K_lon;
             c.gains.K_lat = K_lat;
             c.saturation = saturation;
             c.anti_windup = anti_windup;
             return c;
           }),
           py::arg("params"), py::arg("trim_point"), py::arg("K_lon"), py::arg("K_lat"),
           py::arg("saturation") = true, py::arg("anti_windup") = true);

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
      .def("set_leader",
           [](ScenarioSpec& s, const Eigen::Vector3d& p0, const Eigen::Vector3d& v,
              const std::vector<double>& weights) {
             s.leader.enabled = true;
             s.leader.position0 = p0;
             s.leader.velocity = v;
             s.leader.weights = weights;
           })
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
      .def_readwrite("servo", &ScenarioSpec::servo)
      .def_readwrite("linear", &ScenarioSpec::linear)
      .def_readwrite("duration", &ScenarioSpec::duration)
      .def_readwrite("dt", &ScenarioSpec::dt)
      .def_readwrite("substeps", &ScenarioSpec::substeps)
      .def_readwrite("record_every", &ScenarioSpec::record_every)
      .def_readwrite("settle_threshold", &ScenarioSpec::settle_threshold)
      .def_readwrite("max_slot_error", &ScenarioSpec::max_slot_error)
      .def("validate", [](const ScenarioSpec& s) { validate(s); });

  m.def(
      "simulate",
      [](const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run) {
        auto* o = new SimulationOutput();
        try {
          py::gil_scoped_release release;
          *o = simulate(s, seed, run);
        } catch (...) {
          delete o;
          throw;
        }
        py::capsule owner(o, [](void* p) { delete static_cast<SimulationOutput*>(p); });
        const auto N = static_cast<py::ssize_t>(o->records);
        const auto n = static_cast<py::ssize_t>(o->n);
        py::dict d;
        d["time"] = view(o->time.data(), {N}, owner);
        d["position"] = view(o->position.data(), {N, n, 3}, owner);
        d["cross_coupled_error"] = view(o->cross_coupled.data(), {N, n, 3}, owner);
        d["airspeed"] = view(o->airspeed.data(), {N, n}, owner);
        d["flight_path_angle"] = view(o->flight_path_angle.data(), {N, n}, owner);
        d["course"] = view(o->course.data(), {N, n}, owner);
        d["pitch"] = view(o->pitch.data(), {N, n}, owner);
        d["heading"] = view(o->heading.data(), {N, n}, owner);
        d["bank"] = view(o->bank.data(), {N, n}, owner);
        d["slot_error"] = view(o->slot_error.data(), {N, n}, owner);
        d["formation_error"] = view(o->formation_error.data(), {N}, owner);
        d["diverged"] = o->diverged;
        d["diverged_at"] = o->diverged ? py::object(py::float_(o->diverged_at)) : py::none();
        d["diverged_uav"] = o->diverged ? py::object(py::int_(o->diverged_uav)) : py::none();
        d["reason"] = o->reason;
        d["settling_time"] =
            o->settling_time ? py::object(py::float_(*o->settling_time)) : py::none();
        d["steady_state_error"] = o->steady_state_error;
        return d;
      },
      py::arg("spec"), py::arg("seed") = 0, py::arg("run") = 0,
      "Run one simulation (GIL released); returns a dict of arrays and metrics.");
  m.def("estimator_gains", &estimator_gains, py::arg("pole1"), py::arg("pole2"));
  m.def(
      "stream_normals",
      [](std::uint64_t seed, std::uint64_t run, std::uint64_t uav, int count) {
        NormalStream s(stream_key(seed, run, uav));
        Eigen::VectorXd v(count);
        for (int i = 0; i < count; ++i) v[i] = s.normal();
        return v;
      },
      py::arg("seed"), py::arg("run"), py::arg("uav"), py::arg("count"),
      "The first `count` normals of the noise stream of (seed, run, uav).");
}

}  // namespace uavform::bindings
