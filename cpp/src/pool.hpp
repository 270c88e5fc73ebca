// A fixed team of threads for the per-UAV phases of one run (docs/architecture.md, "Threads"):
// [0, n) is split into one contiguous part per thread, the calling thread takes the first, and
// run() returns when every part is done. The parts depend only on n and the team's size, and
// each UAV's work reads only what the previous phase left, so a run's results do not depend on
// the number of threads. No allocation per call: the job is a function pointer and a context.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace uavform::loop {

class Pool {
 public:
  explicit Pool(int threads);
  ~Pool();
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(workers_.size()) + 1; }

  // body(part, begin, end) on every part of [0, n) (part 0 on the calling thread); rethrows
  // the first part's exception, if any.
  template <class Body>
  void run(int n, const Body& body) {
    run_erased(
        n,
        [](const void* ctx, int part, int b, int e) {
          (*static_cast<const Body*>(ctx))(part, b, e);
        },
        &body);
  }

 private:
  using Job = void (*)(const void*, int, int, int);
  void run_erased(int n, Job job, const void* ctx);
  void work(int part);
  void part_range(int part, int& begin, int& end) const;

  std::vector<std::thread> workers_;
  // A hand-off spins briefly on the atomics (a step's phases follow each other within
  // microseconds), then sleeps on the condition variables; both are set under mu_ so that no
  // wake-up is lost.
  std::mutex mu_;
  std::condition_variable start_, done_;
  Job job_ = nullptr;
  const void* ctx_ = nullptr;
  int n_ = 0;
  std::atomic<int> pending_{0};
  std::atomic<std::uint64_t> generation_{0};
  bool stop_ = false;
  // Polls before sleeping: only while the team fits the machine's hardware threads (a
  // spinning thread beyond them takes the core from the one whose part is not done).
  int spins_ = 0;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace uavform::loop
