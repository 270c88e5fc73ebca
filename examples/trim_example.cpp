// Using the uavform C++ core without Python: trim the paper UAV and print its lon modes.
#include <Eigen/Eigenvalues>
#include <cstdio>

#include "uavform/trim.hpp"

int main() {
  const uavform::AirframeParams p = uavform::paper_uav();
  const uavform::TrimPoint t = uavform::trim(p, 38.0, 500.0);
  std::printf("alpha %.4f deg, elevator %.4f deg, throttle %.4f\n", t.alpha * 57.29577951308232,
              t.elevator * 57.29577951308232, t.throttle);
  const uavform::LinearModel m = uavform::linearize(p, t);
  const Eigen::VectorXcd ev = m.A_lon.eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    std::printf("lon eigenvalue %+.4f %+.4fj\n", ev[i].real(), ev[i].imag());
  }
  return 0;
}
