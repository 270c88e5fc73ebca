// Cooperative guidance: second-order consensus, Eq. (2) with the sign of E1 corrected,
// and the conversion of the desired acceleration into rate commands (Eqs. 3–6, E2/E3).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <span>

namespace uavform {

// What UAV i holds about one neighbour j it hears: j's position coordination variable
// p_j = ρ_F (Eq. 1) expressed in i's formation axes, and j's velocity, both as received
// over the link j → i.
struct NeighbourState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

// The consensus sums of UAV i for one or more velocity gains in one pass over its links:
//   sums[g] = −Σ_k w_k [(p_i − p_k) + gains[g] (v_i − v_k)],
// with p_i, v_i UAV i's own coordination variable and velocity, w_k the weight of its k-th
// in-link (Topology::weights(i)) and neighbour(k) the NeighbourState it holds about that
// neighbour. With the gain γ this is the consensus acceleration of Eq. (2); with the sync
// gain c, the consensus error of Eq. (31), which the simulator forms in the same pass.
template <std::size_t G, class Neighbour>
inline std::array<Eigen::Vector3d, G> consensus_sums(const Eigen::Vector3d& p_i,
                                                     const Eigen::Vector3d& v_i,
                                                     std::span<const double> weights,
                                                     Neighbour&& neighbour,
                                                     const std::array<double, G>& gains) {
  std::array<Eigen::Vector3d, G> sums;
  for (auto& s : sums) s.setZero();
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const NeighbourState& nb = neighbour(k);
    const Eigen::Vector3d dp = p_i - nb.p, dv = v_i - nb.v;
    for (std::size_t g = 0; g < G; ++g) sums[g] -= weights[k] * (dp + gains[g] * dv);
  }
  return sums;
}

// a_i = −Σ_j a_ij [(p_i − p_j) + γ (v_i − v_j)] (Eq. 2, +γ as corrected in docs/errata.md):
// `received` holds what UAV i has about its neighbours, one entry per in-link in the order
// of Topology::neighbours(i), with the link weights `weights` (Topology::weights(i)).
inline Eigen::Vector3d consensus_acceleration(const Eigen::Vector3d& p_i,
                                              const Eigen::Vector3d& v_i,
                                              std::span<const double> weights,
                                              std::span<const NeighbourState> received,
                                              double gamma) {
  const auto at = [&](std::size_t k) -> const NeighbourState& { return received[k]; };
  return consensus_sums<1>(p_i, v_i, weights, at, {gamma})[0];
}

// Virtual leader term −b [(p_i − ρ_L) + γ (v_i − v_L)].
inline Eigen::Vector3d leader_acceleration(double b, const Eigen::Vector3d& p_i,
                                           const Eigen::Vector3d& v_i, const Eigen::Vector3d& p_l,
                                           const Eigen::Vector3d& v_l, double gamma) {
  return -b * ((p_i - p_l) + gamma * (v_i - v_l));
}

struct RateCommand {
  double airspeed_rate;     // V̇ [m/s^2]
  double flight_path_rate;  // γ̇ [rad/s]
  double course_rate;       // χ̇ [rad/s]
};

// Exact inverse of point-mass kinematics at velocity v (docs/guidance.md, `kinematic`; with the
// desired velocity v_d it is also the derivative of `integrated`'s commands):
//   V̇ = a·v̂,  γ̇ = (a_z cos γ − (a_x cos χ + a_y sin χ) sin γ)/V,
//   χ̇ = (a_y cos χ − a_x sin χ)/(V cos γ).
// Written with the velocity components, so no trigonometric calls are needed.
inline RateCommand acceleration_to_rates(const Eigen::Vector3d& a, const Eigen::Vector3d& v) {
  const double h2 = v.x() * v.x() + v.y() * v.y();
  const double h = std::sqrt(h2);
  const double speed2 = h2 + v.z() * v.z();
  const double speed = std::sqrt(speed2);
  RateCommand r{0.0, 0.0, 0.0};
  if (speed <= 1e-9) return r;
  r.airspeed_rate = a.dot(v) / speed;
  if (h > 1e-9) {
    // cos γ = h/V, sin γ = v_z/V, cos χ = v_x/h, sin χ = v_y/h.
    r.flight_path_rate = (a.z() * h - (a.x() * v.x() + a.y() * v.y()) * v.z() / h) / speed2;
    r.course_rate = (a.y() * v.x() - a.x() * v.y()) / h2;
  } else {
    r.flight_path_rate = 0.0;  // vertical flight: course undefined, γ at ±90°
  }
  return r;
}

}  // namespace uavform
