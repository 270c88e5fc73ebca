// The per-run thread team (pool.hpp).
#include "pool.hpp"

#include <stdexcept>
#include <string>

namespace uavform::loop {

namespace {
// Polls before a thread sleeps: about 0.1 ms of pause instructions on this machine (more on
// cores with a longer pause), longer than a step's hand-off between phases.
constexpr int kSpins = 4096;

inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}
}  // namespace

Pool::Pool(int threads) {
  if (threads < 1)
    throw std::invalid_argument("threads = " + std::to_string(threads) + " must be >= 1");
  errors_.resize(static_cast<std::size_t>(threads));
  const unsigned cores = std::thread::hardware_concurrency();
  spins_ = cores == 0 || static_cast<unsigned>(threads) <= cores ? kSpins : 0;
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
    for (int k = 0; k < spins_ && generation_.load(std::memory_order_acquire) == seen; ++k) {
      relax();
    }
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, [&] { return stop_ || generation_.load() != seen; });
      if (stop_) return;
      seen = generation_.load();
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
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mu_);
      done_.notify_one();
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
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    for (auto& e : errors_) e = nullptr;
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_.notify_all();
  int b = 0, e = 0;
  part_range(0, b, e);
  try {
    if (b < e) job(ctx, 0, b, e);
  } catch (...) {
    errors_[0] = std::current_exception();
  }
  for (int k = 0; k < spins_ && pending_.load(std::memory_order_acquire) != 0; ++k) relax();
  {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [&] { return pending_.load(std::memory_order_acquire) == 0; });
  }
  for (const auto& err : errors_) {
    if (err) std::rethrow_exception(err);
  }
}

}  // namespace uavform::loop
