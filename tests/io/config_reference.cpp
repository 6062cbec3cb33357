// Prints docs/configuration.md: every configuration key with its unit, default and allowed
// values, generated from the field lists (auv/io/config_fields.hpp).
//   build/tests/io/config_reference > docs/configuration.md
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/io/config.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Print the configuration reference (docs/configuration.md) generated from the field lists"};
  std::string out;
  app.add_option("--out", out, "write it to this file instead of stdout");
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;
  const std::string doc = auv::io::configuration_reference_markdown();
  if (out.empty()) {
    std::cout << doc;
    return 0;
  }
  std::ofstream f(out);
  if (!(f << doc)) {
    spdlog::error("cannot write {}", out);
    return 1;
  }
  return 0;
}
