// ClockOffsetEstimator: the sliding minimum of one-way delays, and the offset it implies.
#include <catch2/catch.hpp>

#include "auv/core/clock_offset.hpp"

namespace auv {

TEST_CASE("no estimate before min_samples, then the least delay and its negation as the offset", "[clock_offset]") {
  ClockOffsetEstimator e(10, 3);
  e.add(500'000'000 + 30'000);
  e.add(500'000'000 + 10'000);
  CHECK_FALSE(e.min_delay_ns().has_value());
  CHECK_FALSE(e.offset_ns().has_value());
  e.add(500'000'000 + 9'000'000);  // a sample that waited in a queue cannot raise the minimum
  REQUIRE(e.min_delay_ns().has_value());
  CHECK(*e.min_delay_ns() == 500'010'000);
  CHECK(*e.offset_ns() == -500'010'000);  // the writer's clock is 0.5 s behind ours
}

TEST_CASE("the window is one to two blocks: an old minimum is forgotten, a recent one kept", "[clock_offset]") {
  ClockOffsetEstimator e(4, 1);
  e.add(-1'000);                           // the writer's clock was 1 µs ahead (block 1)
  for (int i = 0; i < 3; ++i) e.add(5'000);  // block 1 ends
  CHECK(*e.min_delay_ns() == -1'000);      // still in the previous block
  for (int i = 0; i < 3; ++i) e.add(5'000);
  CHECK(*e.min_delay_ns() == -1'000);
  e.add(5'000);                            // block 2 ends: block 1 leaves the window
  CHECK(*e.min_delay_ns() == 5'000);
}

TEST_CASE("reset forgets the writer: a new one starts without an estimate", "[clock_offset]") {
  ClockOffsetEstimator e(100, 2);
  e.add(1);
  e.add(2);
  REQUIRE(e.offset_ns().has_value());
  e.reset();
  CHECK_FALSE(e.offset_ns().has_value());
  e.add(700);
  e.add(900);
  CHECK(*e.offset_ns() == -700);
}

}  // namespace auv
