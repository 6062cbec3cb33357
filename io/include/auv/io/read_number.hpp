#pragma once
/// The one reading of a YAML number every loader of io shares (run configurations, calibration
/// files): a scalar that parses as a finite double, else a ConfigError naming file, key and reason.
#include <cmath>
#include <string>

#include <yaml-cpp/yaml.h>

#include "auv/io/config.hpp"

namespace auv::io {

/// The finite number node n holds (its key is `key` in `file`); throws ConfigError otherwise.
inline double read_number(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) throw ConfigError(file, key, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(file, key, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) throw ConfigError(file, key, "must be a finite number, got '" + n.Scalar() + "'");
  return v;
}

}  // namespace auv::io
