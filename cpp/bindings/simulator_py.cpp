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
