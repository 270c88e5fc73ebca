// The per-run thread team (pool.hpp).
#include "pool.hpp"

#include <stdexcept>
#include <string>

namespace uavform::loop {

Pool::Pool(int threads) {
  if (threads < 1)
    throw std::invalid_argument("threads = " + std::to_string(threads) + " must be >= 1");
  errors_.resize(static_cast<std::size_t>(threads));
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { work(t); });
}

Pool::~Pool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void Pool::part_range(int part, int& begin, int& end) const {
  const std::int64_t parts = size();
  begin = static_cast<int>(n_ * part / parts);
  end = static_cast<int>(n_ * (part + 1) / parts);
}

void Pool::work(int part) {
  std::uint64_t seen = 0;
  for (;;) {
    Job job = nullptr;
    const void* ctx = nullptr;
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      ctx = ctx_;
    }
    int b = 0, e = 0;
    part_range(part, b, e);
    try {
      if (b < e) job(ctx, part, b, e);
    } catch (...) {
      errors_[static_cast<std::size_t>(part)] = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

void Pool::run_erased(int n, Job job, const void* ctx) {
  if (workers_.empty()) {
    if (n > 0) job(ctx, 0, 0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = job;
    ctx_ = ctx;
    n_ = n;
    pending_ = static_cast<int>(workers_.size());
    for (auto& e : errors_) e = nullptr;
    ++generation_;
  }
  start_.notify_all();
  int b = 0, e = 0;
  part_range(0, b, e);
  try {
    if (b < e) job(ctx, 0, b, e);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [&] { return pending_ == 0; });
  }
  for (const auto& err : errors_) {
    if (err) std::rethrow_exception(err);
  }
}

}  // namespace uavform::loop
