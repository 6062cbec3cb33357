// step_allocations: heap allocations (operator new calls) during N controller steps of the paper's
// configuration, after one warm-up step. Prints {"steps": N, "allocations": K}; K should be 0
// (tests/controller's "a step allocates nothing" asserts it for the loop). A benchmark figure for
// bench/run.sh: no threshold here.
#include <cstdio>
#include <cstdlib>

#include "../tests/support/allocation_counter.hpp"
#include "auv/core/controller.hpp"
#include "auv/core/scenario.hpp"

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 10000;
  if (steps <= 0) {
    std::fprintf(stderr, "usage: step_allocations [STEPS > 0]\n");
    return 2;
  }
  const auv::ScenarioConfig c{};
  auv::ApismController ctl(auv::nominal_model(c), auv::thruster_matrix(c), auv::controller_params(c));
  auv::VehicleState x = c.plant.initial;
  (void)ctl.step(0.01, x, auv::sample_reference(c.reference, 0.0));  // warm-up, not counted
  const std::size_t before = g_allocations.load();
  double t = 0.01, acc = 0.0;
  for (long k = 0; k < steps; ++k, t += 0.01) {
    x.t = t;
    acc += ctl.step(0.01, x, auv::sample_reference(c.reference, t)).u(0);
  }
  const std::size_t allocations = g_allocations.load() - before;
  std::printf("{\"steps\": %ld, \"allocations\": %zu, \"counting\": %s, \"checksum\": %g}\n", steps, allocations,
              AUV_COUNT_ALLOCATIONS ? "true" : "false", acc);
  return 0;
}
