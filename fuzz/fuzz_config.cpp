// libFuzzer target: the YAML configuration loader. Any text either loads or is refused with a
// ConfigError (file, key, reason); anything else (another exception, a crash, a sanitizer report, a
// hang) is a bug. A configuration that loads is written back (to_yaml, a run folder's config.yaml)
// and must load again to an equal configuration: run folders are re-runnable.
#include <cstddef>
#include <cstdint>
#include <string>

#include "auv/io/config.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auv::fuzz::only_throws<auv::io::ConfigError>([&] {
    const auv::io::RunConfig rc = auv::io::load_run_config_from_string(text, "fuzz.yaml");
    const std::string resolved = auv::io::to_yaml(rc);
    auv::io::RunConfig again;
    try {
      again = auv::io::load_run_config_from_string(resolved, "resolved.yaml");
    } catch (const auv::io::ConfigError& e) {
      auv::fuzz::fail(std::string("the resolved configuration does not load again: ") + e.what() + "\n" + resolved);
    }
    if (!auv::io::equal(rc, again))
      auv::fuzz::fail("the resolved configuration loads to another value at " + auv::io::first_difference(rc, again));
  });
  return 0;
}
