// The per-run thread team (cpp/src/pool.hpp): every index once, in parts that depend only on n
// and the team's size, and a part's exception rethrown on the caller.
#include "../../cpp/src/pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace {

using uavform::loop::Pool;

TEST(Pool, EveryIndexOnceInFixedParts) {
  for (const int threads : {1, 2, 3, 8}) {
    Pool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (const int n : {0, 1, 5, 1000}) {
      std::vector<int> seen(static_cast<std::size_t>(n), 0),
          part_of(static_cast<std::size_t>(n), -1);
      for (int repeat = 0; repeat < 50; ++repeat) {
        pool.run(n, [&](int part, int b, int e) {
          for (int i = b; i < e; ++i) {
            ++seen[static_cast<std::size_t>(i)];
            if (repeat == 0) part_of[static_cast<std::size_t>(i)] = part;
            EXPECT_EQ(part_of[static_cast<std::size_t>(i)], part);
          }
        });
      }
      for (const int s : seen) EXPECT_EQ(s, 50);
    }
  }
}

TEST(Pool, RethrowsAPartsException) {
  Pool pool(3);
  EXPECT_THROW(pool.run(30,
                        [](int part, int, int) {
                          if (part == 2) throw std::runtime_error("part 2");
                        }),
               std::runtime_error);
  std::atomic<int> count{0};
  pool.run(30, [&](int, int b, int e) { count += e - b; });  // still usable
  EXPECT_EQ(count.load(), 30);
  EXPECT_THROW(Pool(0), std::invalid_argument);
}

}  // namespace
