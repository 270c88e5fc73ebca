// Registration functions of the pybind11 module uavform._core, one per C++ header group.
#pragma once

#include <pybind11/pybind11.h>

namespace uavform::bindings {

void bind_airframe(pybind11::module_& m);
void bind_trim(pybind11::module_& m);
void bind_place(pybind11::module_& m);
void bind_servo(pybind11::module_& m);
void bind_topology(pybind11::module_& m);
void bind_conditions(pybind11::module_& m);
void bind_air(pybind11::module_& m);
void bind_scenario_spec(pybind11::module_& m);
void bind_simulator(pybind11::module_& m);
void bind_stability(pybind11::module_& m);
void bind_monte_carlo(pybind11::module_& m);
void bind_noise_covariance(pybind11::module_& m);

}  // namespace uavform::bindings
