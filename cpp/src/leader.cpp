// The virtual leader's path in closed form (docs/missions.md, "The leader's path").
#include "uavform/leader.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace uavform {
namespace {

[[noreturn]] void bad(std::size_t k, const std::string& key, const std::string& what) {
  throw std::invalid_argument("trajectory[" + std::to_string(k) + "]." + key + ": " + what);
}

// sin(x)/x, exact at 0 and accurate near it (the series to x⁴ below 1e-3: error < 1e-19).
double sinc(double x) {
  if (std::abs(x) < 1e-3) return 1.0 - x * x / 6.0 + x * x * x * x / 120.0;
  return std::sin(x) / x;
}

}  // namespace

LeaderPath::LeaderPath(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                       const std::vector<LeaderSegment>& segments, bool needs_course)
    : segments_(segments) {
  Start s;
  s.p = position;
  s.speed = velocity.head<2>().norm();
  s.course = s.speed > 0.0 ? std::atan2(velocity.y(), velocity.x()) : 0.0;
  s.climb = velocity.z();
  if (needs_course && !(s.speed > 0.0)) {
    throw std::invalid_argument(
        "velocity: the leader's axes need a horizontal velocity (formation.frame = \"leader\")");
  }
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const LeaderSegment& g = segments[k];
    if (g.kind == SegmentKind::kSpeed) {
      if (!(std::isfinite(g.target) && g.target > 0.0)) bad(k, "target", "must be finite and > 0");
      if (!(std::isfinite(g.accel) && g.accel > 0.0)) bad(k, "accel", "must be finite and > 0");
    } else {
      if (!(std::isfinite(g.duration) && g.duration >= 0.0)) {
        bad(k, "duration", "must be finite and >= 0");
      }
      if (!std::isfinite(g.rate)) bad(k, "rate", "must be finite");
      if (g.kind == SegmentKind::kClimb && !(g.duration > 0.0)) {
        bad(k, "duration", "a climb needs a duration > 0");
      }
      if (g.kind == SegmentKind::kTurn && g.rate != 0.0 && !(s.speed > 0.0)) {
        bad(k, "rate", "a turn needs a horizontal speed > 0 where it starts");
      }
    }
    starts_.push_back(s);
    const double T =
        g.kind == SegmentKind::kSpeed ? std::abs(g.target - s.speed) / g.accel : g.duration;
    const LeaderState e = fly(s, &g, T);
    s.t += T;
    s.p = e.position;
    s.speed = e.velocity.head<2>().norm();
    s.course = e.course;
    s.climb = e.velocity.z();
  }
  starts_.push_back(s);
}

LeaderState LeaderPath::fly(const Start& s, const LeaderSegment* seg, double tau) {
  LeaderState o;
  const SegmentKind kind = seg ? seg->kind : SegmentKind::kStraight;
  double chi = s.course, u = s.speed, along = u * tau;  // course, speed, distance flown
  double climb = s.climb, dz = s.climb * tau, az = 0.0, a_along = 0.0;
  Eigen::Vector2d horizontal;
  if (kind == SegmentKind::kTurn) {
    // χ(τ) = χ0 + ωτ; the chord of the arc: u τ sinc(ωτ/2) along χ0 + ωτ/2.
    const double w = seg->rate;
    const double mid = s.course + 0.5 * w * tau;
    chi = s.course + w * tau;
    horizontal = u * tau * sinc(0.5 * w * tau) * Eigen::Vector2d(std::cos(mid), std::sin(mid));
    o.course_rate = w;
    o.acceleration.head<2>() = u * w * Eigen::Vector2d(-std::sin(chi), std::cos(chi));
  } else {
    if (kind == SegmentKind::kClimb) {
      // Climb rate r (1 − cos 2πτ/T) on top of the one at the start: the altitude gains r T,
      // and the climb rate and its derivative are back where they were at both ends.
      const double r = seg->rate, T = seg->duration, f = 2.0 * std::numbers::pi / T;
      climb += r * (1.0 - std::cos(f * tau));
      dz += r * (tau - std::sin(f * tau) / f);
      az = r * f * std::sin(f * tau);
    } else if (kind == SegmentKind::kSpeed) {
      a_along = seg->target >= s.speed ? seg->accel : -seg->accel;
      along = u * tau + 0.5 * a_along * tau * tau;
      u += a_along * tau;
    }
    horizontal = along * Eigen::Vector2d(std::cos(chi), std::sin(chi));
    o.acceleration.head<2>() = a_along * Eigen::Vector2d(std::cos(chi), std::sin(chi));
  }
  o.course = chi;
  o.position = s.p + Eigen::Vector3d(horizontal.x(), horizontal.y(), dz);
  o.velocity = {u * std::cos(chi), u * std::sin(chi), climb};
  o.acceleration.z() = az;
  return o;
}

LeaderState LeaderPath::at(double t) const {
  if (starts_.empty()) return {};
  // The segment flown at t: the last one started at or before it (none yet: the first).
  std::size_t k = 0;
  while (k + 1 < starts_.size() && starts_[k + 1].t <= t) ++k;
  const bool after_last = k + 1 == starts_.size();
  return fly(starts_[k], after_last ? nullptr : &segments_[k], t - starts_[k].t);
}

}  // namespace uavform
