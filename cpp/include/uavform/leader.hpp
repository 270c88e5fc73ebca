// The virtual leader's planned path (docs/missions.md): a start position and velocity and a
// list of segments flown one after the other — straight, a level turn at a constant rate, a
// climb, a change of speed — evaluated in closed form, continuous in position and velocity
// at every joint. After the last segment the leader flies straight on.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uavform {

enum class SegmentKind { kStraight, kTurn, kClimb, kSpeed };

struct LeaderSegment {
  SegmentKind kind = SegmentKind::kStraight;
  double duration = 0.0;  // [s]: straight, turn, climb (a speed segment lasts until its target)
  double rate = 0.0;      // turn: course rate [rad/s], + to the right; climb: mean climb [m/s]
  double target = 0.0;    // speed: the horizontal speed to reach [m/s], > 0
  double accel = 0.0;     // speed: |d(speed)/dt| [m/s²], > 0
};

// The leader at one instant, ground frame G (x north, y east, z up).
struct LeaderState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double course = 0.0;       // direction of the horizontal velocity from north [rad]
  double course_rate = 0.0;  // [rad/s]
};

class LeaderPath {
 public:
  LeaderPath() = default;
  // Validates the segments (std::invalid_argument naming "trajectory[k].duration" and so
  // on): finite durations >= 0 (> 0 for a climb), finite rates, a speed segment's target and
  // accel > 0, and a horizontal speed > 0 wherever a turn starts or `needs_course` asks for
  // the leader's axes (the formation frame "leader").
  LeaderPath(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
             const std::vector<LeaderSegment>& segments, bool needs_course = false);

  [[nodiscard]] LeaderState at(double t) const;
  // When the last segment ends [s].
  [[nodiscard]] double end_time() const { return starts_.empty() ? 0.0 : starts_.back().t; }

 private:
  // The leader where a segment starts: time, position, horizontal speed, course, climb rate.
  struct Start {
    double t = 0.0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double speed = 0.0, course = 0.0, climb = 0.0;
  };
  static LeaderState fly(const Start& s, const LeaderSegment* seg, double tau);
  std::vector<LeaderSegment> segments_;
  std::vector<Start> starts_;  // one per segment, then the end of the last
};

}  // namespace uavform
