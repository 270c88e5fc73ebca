// The pybind11 module uavform._core: a thin layer over the C++ library.
#include "bindings.hpp"

#ifndef UAVFORM_VERSION
#define UAVFORM_VERSION "0.0.0"
#endif

PYBIND11_MODULE(_core, m) {
  m.doc() = "uavform C++ core (6-DOF airframe, trim, linearization)";
  m.attr("__version__") = UAVFORM_VERSION;
  uavform::bindings::bind_airframe(m);
  uavform::bindings::bind_trim(m);
  uavform::bindings::bind_place(m);
  uavform::bindings::bind_servo(m);
  uavform::bindings::bind_topology(m);
  uavform::bindings::bind_conditions(m);
  uavform::bindings::bind_air(m);
  uavform::bindings::bind_scenario_spec(m);
  uavform::bindings::bind_simulator(m);
  uavform::bindings::bind_stability(m);
  uavform::bindings::bind_monte_carlo(m);
  uavform::bindings::bind_noise_covariance(m);
}
