// Bindings for servo.hpp: servo design and the single-UAV step response.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/servo.hpp"

namespace py = pybind11;

namespace uavform::bindings {

LinearModel linear_model_from(const Eigen::Matrix<double, 6, 6>& A_lon,
                              const Eigen::Matrix<double, 6, 2>& B_lon,
                              const Eigen::Matrix<double, 2, 6>& C_lon,
                              const Eigen::Matrix<double, 7, 7>& A_lat,
                              const Eigen::Matrix<double, 7, 2>& B_lat,
                              const Eigen::Matrix<double, 1, 7>& C_lat) {
  LinearModel m;
  m.A_lon = A_lon;
  m.B_lon = B_lon;
  m.C_lon = C_lon;
  m.A_lat = A_lat;
  m.B_lat = B_lat;
  m.C_lat = C_lat;
  m.A.setZero();
  m.B.setZero();
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) m.A(kLonStates[r], kLonStates[c]) = A_lon(r, c);
    for (int c = 0; c < 2; ++c) m.B(kLonStates[r], kLonInputs[c]) = B_lon(r, c);
  }
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 7; ++c) m.A(kLatStates[r], kLatStates[c]) = A_lat(r, c);
    for (int c = 0; c < 2; ++c) m.B(kLatStates[r], kLatInputs[c]) = B_lat(r, c);
  }
  return m;
}

void bind_servo(py::module_& m) {
  py::class_<ServoGains>(m, "ServoGainsData")
      .def_readonly("K_lon", &ServoGains::K_lon)
      .def_readonly("K_lat", &ServoGains::K_lat)
      .def_readonly("poles_lon", &ServoGains::poles_lon)
      .def_readonly("poles_lat", &ServoGains::poles_lat)
      .def_readonly("method", &ServoGains::method);

  py::enum_<ServoMethod>(m, "ServoMethod")
      .value("place", ServoMethod::kPlace)
      .value("lqr", ServoMethod::kLqr)
      .value("given", ServoMethod::kGiven);
  py::class_<ServoDesignSpec>(m, "ServoDesignSpec",
                              "An inner-loop design request; empty fields take the defaults.")
      .def(py::init<>())
      .def_readwrite("method", &ServoDesignSpec::method)
      .def_readwrite("poles_lon", &ServoDesignSpec::poles_lon)
      .def_readwrite("poles_lat", &ServoDesignSpec::poles_lat)
      .def_readwrite("Q_lon", &ServoDesignSpec::Q_lon)
      .def_readwrite("R_lon", &ServoDesignSpec::R_lon)
      .def_readwrite("Q_lat", &ServoDesignSpec::Q_lat)
      .def_readwrite("R_lat", &ServoDesignSpec::R_lat)
      .def_readwrite("K_lon", &ServoDesignSpec::K_lon)
      .def_readwrite("K_lat", &ServoDesignSpec::K_lat);
  py::class_<InnerLoopDesign>(m, "InnerLoopDesign", "Trim point, linear model and gains.")
      .def_readonly("trim", &InnerLoopDesign::trim)
      .def_readonly("linear", &InnerLoopDesign::linear)
      .def_readonly("gains", &InnerLoopDesign::gains)
      .def("__copy__", [](const InnerLoopDesign& d) { return d; })
      .def(
          "__deepcopy__", [](const InnerLoopDesign& d, py::dict) { return d; }, py::arg("memo"));
  m.def(
      "design_inner_loop",
      [](const AirframeParams& p, double airspeed, double altitude, const ServoDesignSpec& r) {
        py::gil_scoped_release release;
        return design_inner_loop(p, airspeed, altitude, r);
      },
      py::arg("params"), py::arg("airspeed"), py::arg("altitude"), py::arg("request"),
      "Trim, linearization and gains in one call; errors name the scenario key.");

  m.def("default_poles_lon", &default_poles_lon);
  m.def("default_poles_lat", &default_poles_lat);
  m.def("linear_model", &linear_model_from, py::arg("A_lon"), py::arg("B_lon"), py::arg("C_lon"),
        py::arg("A_lat"), py::arg("B_lat"), py::arg("C_lat"),
        "Build the C++ linear model from the channel matrices.");
  m.def(
      "augmented_pairs",
      [](const LinearModel& lin) {
        const AugmentedPair lon = augmented_lon(lin), lat = augmented_lat(lin);
        return py::make_tuple(lon.A, lon.B, lat.A, lat.B);
      },
      py::arg("linear_model"), "(A_lon_aug, B_lon_aug, A_lat_aug, B_lat_aug) of Eq. (17).");
  m.def("check_servo_design", &check_servo_design, py::arg("linear_model"));
  m.def(
      "design_servo_place",
      [](const LinearModel& lin, const Eigen::VectorXcd& pl, const Eigen::VectorXcd& pt) {
        py::gil_scoped_release release;
        return design_servo_place(lin, pl, pt);
      },
      py::arg("linear_model"), py::arg("poles_lon"), py::arg("poles_lat"));
  m.def(
      "design_servo_lqr",
      [](const LinearModel& lin, const Eigen::MatrixXd& Ql, const Eigen::MatrixXd& Rl,
         const Eigen::MatrixXd& Qt, const Eigen::MatrixXd& Rt) {
        py::gil_scoped_release release;
        return design_servo_lqr(lin, Ql, Rl, Qt, Rt);
      },
      py::arg("linear_model"), py::arg("Q_lon"), py::arg("R_lon"), py::arg("Q_lat"),
      py::arg("R_lat"));

  m.def(
      "servo_step_response",
      [](const AirframeParams& params, const TrimPoint& trim, const LinearModel& lin,
         const ServoGain& K_lon, const ServoGain& K_lat, bool nonlinear, double airspeed_step,
         double flight_path_step, double course_step, double duration, double dt, bool saturation,
         bool anti_windup) {
        ServoConfig cfg;
        cfg.params = params;
        cfg.trim = trim;
        cfg.gains.K_lon = K_lon;
        cfg.gains.K_lat = K_lat;
        cfg.saturation = saturation;
        cfg.anti_windup = anti_windup;
        ServoStepResult r;
        {
          py::gil_scoped_release release;
          r = servo_step_response(cfg, lin, nonlinear ? PlantKind::kNonlinear : PlantKind::kLinear,
                                  airspeed_step, flight_path_step, course_step, duration, dt);
        }
        return py::make_tuple(r.series, r.diverged, r.diverged_at, r.reason);
      },
      py::arg("params"), py::arg("trim_point"), py::arg("linear_model"), py::arg("K_lon"),
      py::arg("K_lat"), py::arg("nonlinear"), py::arg("airspeed_step"), py::arg("flight_path_step"),
      py::arg("course_step"), py::arg("duration"), py::arg("dt"), py::arg("saturation"),
      py::arg("anti_windup"),
      "One UAV under the inner loop after reference steps; returns (series, diverged, "
      "diverged_at, reason).");
}

}  // namespace uavform::bindings
