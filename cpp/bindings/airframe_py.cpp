// Bindings for airframe.hpp, atmosphere.hpp and dynamics.hpp.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/airframe.hpp"
#include "uavform/atmosphere.hpp"
#include "uavform/dynamics.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_airframe(py::module_& m) {
  auto cls = py::class_<AirframeParams>(m, "AirframeParams",
                                        "Airframe parameter set (SI units, radians).");
  cls.def(py::init<>());
  for (const auto& f : airframe_fields()) {
    auto member = f.member;
    cls.def_property(
        std::string(f.name).c_str(), [member](const AirframeParams& p) { return p.*member; },
        [member](AirframeParams& p, double v) { p.*member = v; },
        std::string(f.description).c_str());
  }
  cls.def("validate", &validate, "Raise ValueError naming the first invalid field.");
  cls.def("__copy__", [](const AirframeParams& p) { return p; });
  cls.def(
      "__deepcopy__", [](const AirframeParams& p, py::dict) { return p; }, py::arg("memo"));

  m.def(
      "airframe_fields",
      [] {
        std::vector<std::tuple<std::string, std::string, std::string>> out;
        for (const auto& f : airframe_fields()) {
          out.emplace_back(std::string(f.name), std::string(f.group), std::string(f.description));
        }
        return out;
      },
      "(name, group, description) of every airframe parameter, in declaration order.");
  m.def("paper_uav", &paper_uav, "The built-in paper UAV parameter set (docs/airframe.md).");
  m.def("isa_density", &isa_density, py::arg("altitude"), "ISA air density [kg/m^3].");

  py::class_<ModelOptions>(m, "ModelOptions")
      .def(py::init<>())
      .def_readwrite("aerodynamics", &ModelOptions::aerodynamics)
      .def_readwrite("thrust", &ModelOptions::thrust)
      .def_readwrite("gravity", &ModelOptions::gravity)
      .def_readwrite("clip_commands", &ModelOptions::clip_commands);

  m.attr("STATE_NAMES") =
      py::make_tuple("north", "east", "down", "u", "v", "w", "roll", "pitch", "heading", "p", "q",
                     "r", "elevator", "aileron", "rudder", "throttle");
  m.attr("CONTROL_NAMES") = py::make_tuple("elevator", "aileron", "rudder", "throttle");

  m.def(
      "derivative",
      [](const AirframeParams& p, const State& x, const Control& u, const ModelOptions& opt) {
        validate(p);
        return derivative(p, x, u, opt);
      },
      py::arg("params"), py::arg("state"), py::arg("controls"),
      py::arg_v("options", ModelOptions{}, "ModelOptions()"),
      "Time derivative of the 16-element 6-DOF state under actuator commands.");

  m.def(
      "fly_open_loop",
      [](const AirframeParams& p, const State& x0, const Control& u_trim,
         const Eigen::Ref<const ControlSeries>& offsets, double dt, int substeps,
         const ModelOptions& opt) {
        OpenLoopResult r;
        {
          py::gil_scoped_release release;
          r = fly_open_loop(p, x0, u_trim, offsets, dt, substeps, opt);
        }
        return py::make_tuple(r.states, r.diverged, r.diverged_at, r.reason);
      },
      py::arg("params"), py::arg("x0"), py::arg("u_trim"), py::arg("offsets"), py::arg("dt"),
      py::arg("substeps") = 1, py::arg_v("options", ModelOptions{}, "ModelOptions()"),
      "Integrate one aircraft under held commands; returns (states, diverged, diverged_at, "
      "reason).");
}

}  // namespace uavform::bindings
