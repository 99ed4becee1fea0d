#include "og/core/ordered_pipeline.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace og {
namespace {

// Items of uneven cost so that threads finish out of order.
void unevenWork(std::size_t i) {
  std::this_thread::sleep_for(std::chrono::microseconds((i * 7919) % 5 * 200));
}

TEST(OrderedPipeline, ConsumesEveryItemInOrderForAnyThreadCount) {
  for (int threads : {1, 2, 4, 7}) {
    std::vector<std::size_t> consumed;
    std::vector<long> values;
    orderedPipeline<long>(
        50, {.window = 3, .threads = threads}, [](std::size_t i) { return static_cast<long>(i); },
        [](std::size_t i, long& v) {
          unevenWork(i);
          v = v * v + 1;
        },
        [&](std::size_t i, long& v) {
          consumed.push_back(i);
          values.push_back(v);
        });
    ASSERT_EQ(consumed.size(), 50u) << threads << " threads";
    for (std::size_t i = 0; i < 50; ++i) {
      EXPECT_EQ(consumed[i], i);
      EXPECT_EQ(values[i], static_cast<long>(i * i + 1));
    }
  }
}

TEST(OrderedPipeline, SerialReadsRunOneAtATimeInOrder) {
  std::vector<std::size_t> reads;
  std::atomic<int> inside{0};
  int most_inside = 0;
  std::mutex m;
  orderedPipeline<std::size_t>(
      40, {.window = 6, .parallel_read = false, .threads = 4},
      [&](std::size_t i) {
        const int now = ++inside;
        {
          std::lock_guard g(m);
          most_inside = std::max(most_inside, now);
          reads.push_back(i);
        }
        unevenWork(i);
        --inside;
        return i;
      },
      [](std::size_t i, std::size_t&) { unevenWork(i + 1); }, [](std::size_t, std::size_t&) {});
  ASSERT_EQ(reads.size(), 40u);
  for (std::size_t i = 0; i < reads.size(); ++i) EXPECT_EQ(reads[i], i);
  EXPECT_EQ(most_inside, 1);
}

TEST(OrderedPipeline, NoMoreThanTheWindowIsAliveAtOnce) {
  std::atomic<int> alive{0};
  int most = 0;
  std::mutex m;
  orderedPipeline<int>(
      60, {.window = 5, .threads = 4},
      [&](std::size_t) {
        const int now = ++alive;
        std::lock_guard g(m);
        most = std::max(most, now);
        return 0;
      },
      [](std::size_t i, int&) { unevenWork(i); },
      [&](std::size_t i, int&) {
        unevenWork(i + 2);
        --alive;
      });
  EXPECT_LE(most, 5);
  EXPECT_GE(most, 1);
}

TEST(OrderedPipeline, TheFirstFailureInOrderIsThrownAndNothingAfterItIsConsumed) {
  for (int threads : {1, 3}) {
    // The work of item 9 fails and so does the consumption of item 6: 6 comes first.
    std::vector<std::size_t> consumed;
    try {
      orderedPipeline<int>(
          30, {.window = 8, .threads = threads}, [](std::size_t) { return 0; },
          [](std::size_t i, int&) {
            if (i == 9) throw std::runtime_error("work 9");
          },
          [&](std::size_t i, int&) {
            if (i == 6) throw std::runtime_error("consume 6");
            consumed.push_back(i);
          });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "consume 6");
    }
    EXPECT_EQ(consumed, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));

    // A read failure alone: everything before it is consumed, then it is thrown.
    consumed.clear();
    try {
      orderedPipeline<int>(
          30, {.window = 4, .parallel_read = threads == 1, .threads = threads},
          [](std::size_t i) {
            if (i == 11) throw std::invalid_argument("read 11");
            return 0;
          },
          [](std::size_t, int&) {}, [&](std::size_t i, int&) { consumed.push_back(i); });
      FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "read 11");
    }
    ASSERT_EQ(consumed.size(), 11u);
    EXPECT_EQ(consumed.back(), 10u);
  }
}

TEST(OrderedPipeline, NothingToDo) {
  bool called = false;
  orderedPipeline<int>(
      0, {}, [&](std::size_t) {
        called = true;
        return 0;
      },
      [](std::size_t, int&) {}, [](std::size_t, int&) {});
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace og
