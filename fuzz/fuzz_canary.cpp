// libFuzzer target with a planted bug, for the harness's own test (tests/fuzz, `fuzz_finds_crash`):
// an input starting with "!" reads one byte past a heap block, which AddressSanitizer reports.
// The test checks that such a report fails the run and that the reproducer's path is printed;
// it is never part of the targets fuzz/run.sh runs by default, and has no corpus.
#include <cstddef>
#include <cstdint>
#include <memory>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || data[0] != '!') return 0;
  const std::unique_ptr<std::uint8_t[]> copy(new std::uint8_t[size]);
  for (std::size_t i = 0; i < size; ++i) copy[i] = data[i];
  volatile std::uint8_t past = copy[size];  // the planted heap-buffer-overflow
  return past == 0 ? 0 : 0;
}
