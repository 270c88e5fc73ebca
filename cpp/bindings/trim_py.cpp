// Bindings for trim.hpp: TrimError, trim, linearize.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/trim.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_trim(py::module_& m) {
  py::register_exception<TrimError>(m, "TrimError", PyExc_ValueError);

  py::class_<TrimPoint>(m, "TrimPoint", "Straight-flight trim (SI units, radians).")
      .def(py::init<>())
      .def_readwrite("airspeed", &TrimPoint::airspeed)
      .def_readwrite("altitude", &TrimPoint::altitude)
      .def_readwrite("flight_path_angle", &TrimPoint::flight_path_angle)
      .def_readwrite("alpha", &TrimPoint::alpha)
      .def_readwrite("beta", &TrimPoint::beta)
      .def_readwrite("theta", &TrimPoint::theta)
      .def_readwrite("elevator", &TrimPoint::elevator)
      .def_readwrite("aileron", &TrimPoint::aileron)
      .def_readwrite("rudder", &TrimPoint::rudder)
      .def_readwrite("throttle", &TrimPoint::throttle)
      .def_readwrite("residual", &TrimPoint::residual)
      .def_readwrite("iterations", &TrimPoint::iterations)
      .def("state", &TrimPoint::state, py::arg("heading") = 0.0,
           "16-element 6-DOF state at the trim, position (0, 0, -altitude).")
      .def("controls", &TrimPoint::controls,
           "Actuator commands (elevator, aileron, rudder, throttle).");

  m.def(
      "trim",
      [](const AirframeParams& p, double airspeed, double altitude, double gamma) {
        py::gil_scoped_release release;
        return trim(p, airspeed, altitude, gamma);
      },
      py::arg("params"), py::arg("airspeed"), py::arg("altitude"),
      py::arg("flight_path_angle") = 0.0);
  m.def("trim_residual", &trim_residual, py::arg("params"), py::arg("trim_point"));

  py::enum_<DiffMethod>(m, "DiffMethod")
      .value("five_point", DiffMethod::kFivePoint)
      .value("central", DiffMethod::kCentral);

  py::class_<LinearModel>(m, "LinearModelData")
      .def_readonly("A_lon", &LinearModel::A_lon)
      .def_readonly("B_lon", &LinearModel::B_lon)
      .def_readonly("C_lon", &LinearModel::C_lon)
      .def_readonly("A_lat", &LinearModel::A_lat)
      .def_readonly("B_lat", &LinearModel::B_lat)
      .def_readonly("C_lat", &LinearModel::C_lat)
      .def_readonly("A", &LinearModel::A)
      .def_readonly("B", &LinearModel::B)
      .def_readonly("max_cross_coupling", &LinearModel::max_cross_coupling);

  m.def(
      "linearize",
      [](const AirframeParams& p, const TrimPoint& t, DiffMethod method, double step) {
        LinearizeOptions opt;
        opt.method = method;
        opt.step = step;
        return linearize(p, t, opt);
      },
      py::arg("params"), py::arg("trim_point"),
      py::arg_v("method", DiffMethod::kFivePoint, "DiffMethod.five_point"), py::arg("step") = 0.0);
  m.def("aero_state_derivative", &aero_state_derivative, py::arg("params"), py::arg("z"),
        py::arg("controls"), py::arg("altitude"),
        "d/dt of z = [V, alpha, beta, phi, theta, psi, p, q, r, de, da, dr, dt].");
}

}  // namespace uavform::bindings
