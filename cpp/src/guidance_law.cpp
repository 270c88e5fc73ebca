// The paper's law on the observation (guidance_law.hpp, docs/own_law.md).
#include "uavform/guidance_law.hpp"

#include <cstddef>

namespace uavform {

void ConsensusLaw::command(const GuidanceObservation& o, Eigen::Ref<Eigen::Matrix3Xd> a) {
  const double g = o.gamma;
  for (int i = 0; i < o.n; ++i) {
    const Eigen::Vector3d p = o.position.col(i) - o.offsets.col(i);
    const Eigen::Vector3d v = o.velocity.col(i) - o.offset_velocity.col(i);
    Eigen::Vector3d acc = Eigen::Vector3d::Zero();
    for (int l = o.indptr[static_cast<std::size_t>(i)];
         l < o.indptr[static_cast<std::size_t>(i) + 1]; ++l) {
      if (!o.active[static_cast<std::size_t>(l)]) continue;
      const Eigen::Vector3d q = o.received_position.col(l) - o.received_offsets.col(l);
      const Eigen::Vector3d r = o.received_velocity.col(l) - o.received_offset_velocity.col(l);
      acc -= o.weights[l] * ((p - q) + g * (v - r));
    }
    if (o.leader && o.leader_weights[i] > 0.0) {
      acc -= o.leader_weights[i] * ((p - o.leader_position) + g * (v - o.leader_velocity));
    }
    acc += o.sync_acceleration.col(i) + o.offset_acceleration.col(i);
    if (o.leader_feedforward) acc += o.leader_acceleration;
    acc += o.avoidance.col(i);
    a.col(i) = acc;
  }
}

}  // namespace uavform
