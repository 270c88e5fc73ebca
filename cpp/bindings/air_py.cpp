// Bindings for air.hpp: the Dryden turbulence intensities.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/dryden.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_air(py::module_& m) {
  m.def(
      "dryden_parameters",
      [](TurbulenceIntensity intensity, double altitude) {
        const DrydenParameters d = dryden_parameters(intensity, altitude);
        return py::make_tuple(Eigen::Vector3d(d.sigma), Eigen::Vector3d(d.length));
      },
      py::arg("intensity"), py::arg("altitude"),
      "(sigma, length) of the Dryden model, each (u, v, w) [m/s], [m]: the light or moderate "
      "table at altitude [m], linear between 50 m and 600 m, the end values outside "
      "(docs/wind.md).");
}

}  // namespace uavform::bindings
