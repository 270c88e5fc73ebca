// The plants' motion over a step (docs/inner_loop.md, docs/guidance.md): the linear plant's
// zero-order-hold transition and its position kinematics, and the ground velocity of the
// linear and nonlinear plants.
#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "simulation_loop.hpp"

namespace uavform::loop {
namespace {

// [Φ Γ] over h: the top rows of exp([[A, B], [0, 0]] h).
template <int N>
Eigen::Matrix<double, N, N + 2> transition(const Eigen::Matrix<double, N, N>& A,
                                           const Eigen::Matrix<double, N, 2>& B, double h) {
  Eigen::Matrix<double, N + 2, N + 2> M = Eigen::Matrix<double, N + 2, N + 2>::Zero();
  M.template topLeftCorner<N, N>() = A * h;
  M.template topRightCorner<N, 2>() = B * h;
  const Eigen::Matrix<double, N + 2, N + 2> E = M.exp();
  return E.template topRows<N>();
}
}  // namespace

LinearStep LinearStep::make(const LinearModel& m, double h) {
  LinearStep t;
  const Eigen::Matrix<double, 6, 8> lon_end = transition<6>(m.A_lon, m.B_lon, h);
  const Eigen::Matrix<double, 6, 8> lon_mid = transition<6>(m.A_lon, m.B_lon, 0.5 * h);
  const Eigen::Matrix<double, 7, 9> lat_end = transition<7>(m.A_lat, m.B_lat, h);
  const Eigen::Matrix<double, 7, 9> lat_mid = transition<7>(m.A_lat, m.B_lat, 0.5 * h);
  t.lon.topRows<6>() = lon_end;
  t.lon.middleRows<3>(kLonMid) = lon_mid.topRows<3>();
  t.lat.topRows<7>() = lat_end;
  t.lat.row(kLatMid) = lat_mid.row(0);      // β
  t.lat.row(kLatMid + 1) = lat_mid.row(2);  // ψ
  return t;
}

namespace {

// sin and cos of a small angle by their Taylor series (|x| <= 0.5: truncation below
// 1e-18, i.e. within rounding of the libm values); larger angles go to libm. The common
// |x| <= 1/32 (flight-path angles in formation, course changes over a step) needs only
// the terms through x^7 / x^8 for the same truncation.
[[gnu::always_inline]] inline void sincos_small(double x, double& s, double& c) {
  const double x2 = x * x;
  if (std::abs(x) <= 0x1p-5) {
    s = x * (1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040))));
    c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320))));
    return;
  }
  if (!(std::abs(x) <= 0.5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  s = x * (1.0 + x2 * (-1.0 / 6 +
                       x2 * (1.0 / 120 + x2 * (-1.0 / 5040 +
                                               x2 * (1.0 / 362880 +
                                                     x2 * (-1.0 / 39916800 +
                                                           x2 * (1.0 / 6227020800 +
                                                                 x2 * (-1.0 / 1307674368000))))))));
  c = 1.0 +
      x2 * (-0.5 + x2 * (1.0 / 24 +
                         x2 * (-1.0 / 720 +
                               x2 * (1.0 / 40320 +
                                     x2 * (-1.0 / 3628800 +
                                           x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200)))))));
}

// The same over the whole |x| <= 0.5 with the long series only, evaluated by Estrin's scheme:
// no branch but on the rare larger angle, a short dependency chain. The flight-path angle in
// moving air wanders across 1/32 at random, where the branch above would be mispredicted.

[[gnu::always_inline]] inline void sincos_smooth(double x, double& s, double& c) {
  if (!(std::abs(x) <= 0.5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  static constexpr double ks[8] = {
      1.0,          -1.0 / 6,        1.0 / 120,        -1.0 / 5040,
      1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000};
  static constexpr double kc[8] = {
      1.0,         -0.5,           1.0 / 24,        -1.0 / 720,
      1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600, -1.0 / 87178291200};
  const double z = x * x;
  s = x * air::estrin8(z, ks);
  c = air::estrin8(z, kc);
}

}  // namespace

// Ground velocity of the linear plant: V (cos γ cos χ, cos γ sin χ, sin γ) with
// γ = θ − α, χ = ψ + β in total values (docs/guidance.md).
Eigen::Vector3d linear_velocity(const LonAug& lon, const LatAug& lat, const TrimPoint& t) {
  const double V = t.airspeed + lon[0];
  const double g = (t.theta + lon[2]) - (t.alpha + lon[1]);
  const double c = lat[2] + (t.beta + lat[0]);
  const double cg = std::cos(g), sg = std::sin(g);
  return {V * cg * std::cos(c), V * cg * std::sin(c), V * sg};
}

Eigen::Vector3d nonlinear_velocity(const State& x) {
  const double sp = std::sin(x[kPhi]), cp = std::cos(x[kPhi]);
  const double st = std::sin(x[kTheta]), ct = std::cos(x[kTheta]);
  const double ss = std::sin(x[kPsi]), cs = std::cos(x[kPsi]);
  const double u = x[kU], v = x[kV], w = x[kW];
  return {ct * cs * u + (sp * st * cs - cp * ss) * v + (cp * st * cs + sp * ss) * w,
          ct * ss * u + (sp * st * ss + cp * cs) * v + (cp * st * ss - sp * cs) * w,
          -(-st * u + sp * ct * v + cp * ct * w)};
}

// Course cos/sin are refreshed from libm after this many rotations (each adds about one
// rounding error).
constexpr int kExactCourseEvery = 64;

// The linear plant over sub zero-order-hold steps of h with the inputs held in u.lon/u.lat
// tails, and the position by Simpson's rule on the exact velocity. Kept out of line (and out
// of the phases' file): inlined into the step loop, GCC hoists the transition matrices out of
// the substep loop into registers and spills them to the stack for every UAV.
// The flight-path angle's sine and cosine: the paper's series, or in moving air the smooth one.
template <bool Air>
[[gnu::always_inline]] inline void sincos_gamma(double x, double& s, double& c) {
  if constexpr (Air) {
    sincos_smooth(x, s, c);
  } else {
    sincos_small(x, s, c);
  }
}

template <bool Air>
[[gnu::always_inline]] inline void linear_steps(const LinearStep& ls, const TrimPoint& trim,
                                                double h, int sub, UavWork& u) {
  Eigen::Vector3d v0 = u.vel;
  for (int q = 0; q < sub; ++q) {
    // Step-end state and, below it, the mid-step rows the kinematics need.
    const StepRows yl = ls.step_lon(u.lon);
    const StepRows yt = ls.step_lat(u.lat);
    double sg, cg, sd, cd;
    // Mid-step: γ small, χ a small rotation away from the last step end.
    sincos_gamma<Air>((trim.theta + yl[kLonMid + 2]) - (trim.alpha + yl[kLonMid + 1]), sg, cg);
    sincos_small(yt[kLatMid + 1] + trim.beta + yt[kLatMid] - u.chi, sd, cd);
    const double Vm = trim.airspeed + yl[kLonMid];
    const double cm = u.cos_chi * cd - u.sin_chi * sd, sm = u.sin_chi * cd + u.cos_chi * sd;
    const Eigen::Vector3d vm(Vm * cg * cm, Vm * cg * sm, Vm * sg);
    u.lon.head<6>() = yl.head<6>();
    u.lat.head<7>() = yt.head<7>();
    // Step end: the course's cos/sin by the rotation over the step, from libm every
    // kExactCourseEvery steps so that the rounding of the rotations cannot build up.
    const double chi1 = u.lat[2] + trim.beta + u.lat[0];
    if (++u.course_rotations < kExactCourseEvery) {
      sincos_small(chi1 - u.chi, sd, cd);
      const double c1 = u.cos_chi * cd - u.sin_chi * sd, s1 = u.sin_chi * cd + u.cos_chi * sd;
      u.cos_chi = c1;
      u.sin_chi = s1;
    } else {
      u.course_rotations = 0;
      u.cos_chi = std::cos(chi1);
      u.sin_chi = std::sin(chi1);
    }
    u.chi = chi1;
    sincos_gamma<Air>((trim.theta + u.lon[2]) - (trim.alpha + u.lon[1]), sg, cg);
    const double V1 = trim.airspeed + u.lon[0];
    const Eigen::Vector3d v1(V1 * cg * u.cos_chi, V1 * cg * u.sin_chi, V1 * sg);
    // RK4 on ρ̇ = v(x(t)) with x advanced exactly: Simpson's rule.
    u.pos += (h / 6.0) * (v0 + 4.0 * vm + v1);
    v0 = v1;
  }
  u.vel = v0;
}

// The paper's plant step, and the same in moving air (the flight-path angle's sine and cosine
// by the branch-free series).
[[UAVFORM_STEP_CLONES gnu::noinline]] void advance_linear(const LinearStep& ls,
                                                          const TrimPoint& trim, double h, int sub,
                                                          UavWork& u) {
  linear_steps<false>(ls, trim, h, sub, u);
}

[[UAVFORM_STEP_CLONES gnu::noinline]] void advance_linear_air(const LinearStep& ls,
                                                              const TrimPoint& trim, double h,
                                                              int sub, UavWork& u) {
  linear_steps<true>(ls, trim, h, sub, u);
}

}  // namespace uavform::loop
