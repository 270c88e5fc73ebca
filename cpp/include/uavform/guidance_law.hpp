// Guidance laws from outside the loop (docs/own_law.md): what a law sees at t_k
// (GuidanceObservation) and the interface a law implements (GuidanceLaw). A Simulation given a
// law asks it, once per step, for every UAV's commanded acceleration in the ground frame — the
// output of Eq. (2) in the built-in loop — and flies it through the same conversion to
// references, servo, plant, radio, air and events. ConsensusLaw is the paper's law written on
// the observation: it flies the built-in run.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace uavform {

// G: x north, y east, z up. Columns are UAVs (3 x n) or in-links (3 x m, in the topology's
// compressed sparse rows: the links of receiver i are [indptr[i], indptr[i + 1]), their
// senders indices[...]).
struct GuidanceObservation {
  double time = 0.0;      // t_k [s]
  std::int64_t step = 0;  // k
  int n = 0;
  double gamma = 0.0;  // the velocity gain of Eq. (2) in force
  // Each UAV's own state as the built-in law uses it: the measured position ρ̂ (the
  // estimator's ξ with sync "estimator") and the measured velocity.
  Eigen::Matrix3Xd position, velocity;
  // Its slot offset in force in G (turned by its formation axes: the velocity frame turns
  // them per UAV, the leader frame with the leader), and the slot's velocity and acceleration
  // during a set_offsets transition (zero otherwise).
  Eigen::Matrix3Xd offsets, offset_velocity, offset_acceleration;
  std::vector<int> indptr, indices;  // (n + 1), (m)
  Eigen::VectorXd weights;           // (m): the link weights a_ij
  // Per in-link, what the receiver holds about the sender and the built-in law uses now
  // (extrapolated by the age where the radio extrapolates), and the sender's slot offset and
  // its velocity as the receiver turns them; zeros where the link is not used now.
  Eigen::Matrix3Xd received_position, received_velocity;
  Eigen::Matrix3Xd received_offsets, received_offset_velocity;
  Eigen::VectorXd age;               // (m): age of the data used [s]; +inf where not used
  std::vector<std::uint8_t> active;  // (m): 1 where the built-in law uses the link now
  std::vector<std::uint8_t> alive;   // (n): 1 while the UAV is in the formation
  // The built-in law's terms of state the observation does not carry otherwise: the
  // acceleration sync's −K3 e* − K4 ∫e* (Eqs. 30–32) and the avoidance term
  // (docs/missions.md); zeros when those are off.
  Eigen::Matrix3Xd sync_acceleration, avoidance;
  // The virtual leader (docs/missions.md), when there is one: its reference point, velocity
  // and planned acceleration, whether the scenario feeds that forward, and each UAV's gain b_i.
  bool leader = false, leader_feedforward = false;
  Eigen::Vector3d leader_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d leader_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d leader_acceleration = Eigen::Vector3d::Zero();
  Eigen::VectorXd leader_weights;  // (n)
};

// A guidance law: called once per step, on the thread that steps the run, with the
// observation at t_k; writes the commanded accelerations [m/s²] in G into `acceleration`
// (3 x n, sized by the caller). A UAV lost from the formation flies its last commands
// whatever the law writes for it. An exception propagates out of Simulation::step with the
// run left at t_k.
class GuidanceLaw {
 public:
  GuidanceLaw() = default;
  GuidanceLaw(const GuidanceLaw&) = default;
  GuidanceLaw& operator=(const GuidanceLaw&) = default;
  GuidanceLaw(GuidanceLaw&&) = default;
  GuidanceLaw& operator=(GuidanceLaw&&) = default;
  virtual ~GuidanceLaw() = default;
  virtual void command(const GuidanceObservation& obs,
                       Eigen::Ref<Eigen::Matrix3Xd> acceleration) = 0;
};

// The paper's law, Eq. (2) with +γ (docs/guidance.md), as the built-in loop flies it:
//   a_i = −Σ_l a_l [(ρ_i − δ_i) − (ρ_l − δ_l) + γ ((v_i − δ̇_i) − (v_l − δ̇_l))]   (links used)
//         − b_i [(ρ_i − δ_i) − ρ_L + γ (v_i − δ̇_i − v_L)]                        (a leader)
//         + δ̈_i + a_L (fed forward) + the sync and avoidance terms,
// over the links the observation marks active.
class ConsensusLaw final : public GuidanceLaw {
 public:
  void command(const GuidanceObservation& obs, Eigen::Ref<Eigen::Matrix3Xd> acceleration) override;
};

}  // namespace uavform
