// The plants' motion over a step (docs/inner_loop.md, docs/guidance.md): the linear plant's
// zero-order-hold transition and its position kinematics, and the ground velocity of the
// linear and nonlinear plants.
#include <Eigen/Dense>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "simulation_loop.hpp"
#include "small_angle.hpp"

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

namespace {
// cos and sin of the course chi, turned from the UAV's last step-end course by the change.
// Each turn adds about one rounding error, so every kExactCourseEvery steps (and for a change
// beyond 1/2) they come from libm.
constexpr int kExactCourseEvery = 64;
[[gnu::always_inline]] inline void course_cos_sin(const UavWork& u, double chi, double& c,
                                                  double& s) {
  const double d = chi - u.course;
  if (!(std::abs(d) <= 0.5)) {
    c = std::cos(chi);
    s = std::sin(chi);
    return;
  }
  double sd, cd;
  small_angle::sincos(d, sd, cd);
  c = u.cos_course * cd - u.sin_course * sd;
  s = u.sin_course * cd + u.cos_course * sd;
}
}  // namespace

// The linear plant over sub zero-order-hold steps of h with the inputs held in u.lon/u.lat
// tails, and the position by Simpson's rule on the exact velocity at the substep's start, middle
// and end (docs/guidance.md). Kept out of line (and out of the phases' file): inlined into the
// step loop, GCC hoists the transition matrices out of the substep loop into registers and
// spills them to the stack for every UAV.
[[UAVFORM_STEP_CLONES gnu::noinline]] void advance_linear(const LinearStep& ls,
                                                          const TrimPoint& trim, double h, int sub,
                                                          UavWork& u) {
  Eigen::Vector3d v0 = u.vel;
  for (int q = 0; q < sub; ++q) {
    // Step-end state and, below it, the mid-step rows the kinematics need.
    const StepRows yl = ls.step_lon(u.lon);
    const StepRows yt = ls.step_lat(u.lat);
    double cm, sm;
    course_cos_sin(u, yt[kLatMid + 1] + (trim.beta + yt[kLatMid]), cm, sm);
    double sgm, cgm;
    small_angle::sincos((trim.theta + yl[kLonMid + 2]) - (trim.alpha + yl[kLonMid + 1]), sgm, cgm);
    const double Vm = trim.airspeed + yl[kLonMid];
    const Eigen::Vector3d vm(Vm * cgm * cm, Vm * cgm * sm, Vm * sgm);
    u.lon.head<6>() = yl.head<6>();
    u.lat.head<7>() = yt.head<7>();
    const double chi = u.lat[2] + (trim.beta + u.lat[0]);
    if (++u.course_rotations < kExactCourseEvery) {
      double c1, s1;
      course_cos_sin(u, chi, c1, s1);
      u.course = chi;
      u.cos_course = c1;
      u.sin_course = s1;
    } else {
      u.set_course(chi);
    }
    double sg1, cg1;
    small_angle::sincos((trim.theta + u.lon[2]) - (trim.alpha + u.lon[1]), sg1, cg1);
    const double V1 = trim.airspeed + u.lon[0];
    const Eigen::Vector3d v1(V1 * cg1 * u.cos_course, V1 * cg1 * u.sin_course, V1 * sg1);
    // RK4 on ρ̇ = v(x(t)) with x advanced exactly: Simpson's rule.
    u.pos += (h / 6.0) * (v0 + 4.0 * vm + v1);
    v0 = v1;
  }
  u.vel = v0;
}

}  // namespace uavform::loop
