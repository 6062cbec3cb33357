#include "auv/bridge/bridge_config.hpp"

#include <filesystem>

#include "auv/bridge/yaml_fields.hpp"
#include "auv/io/calibration.hpp"

namespace auv::bridge {

std::string allowed_text(const io::Field& f) {
  const io::Range& r = f.range;
  const auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  std::string s;
  if (std::isfinite(r.lo) && std::isfinite(r.hi))
    s = std::string("within ") + (r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) + (r.hi_open ? ")" : "]");
  else if (std::isfinite(r.lo))
    s = (r.lo_open ? "> " : ">= ") + num(r.lo);
  else
    s = (r.hi_open ? "< " : "<= ") + num(r.hi);
  return *f.unit ? s + " " + f.unit : s;
}

namespace {

BridgeConfig load_document(const YAML::Node& doc, const std::string& file) {
  BridgeConfig c;
  c.source = file;
  read_fields(doc, file, "", c.params, {"device"});
  // The calibration is relative to this file, so a config and its table travel together.
  std::filesystem::path cal = c.params.calibration;
  if (cal.is_relative()) cal = std::filesystem::path(file).parent_path() / cal;
  try {
    c.calibration = io::load_calibration(cal.lexically_normal().string());
  } catch (const io::ConfigError& e) {
    // The calibration's own error names its file, key and reason; say which key pointed at it.
    if (e.key() == "(file)") throw io::ConfigError(file, "calibration", e.file() + ": " + e.reason());
    throw;
  }
  const YAML::Node device = doc["device"];
  if (!device) throw io::ConfigError(file, "device", "missing: the device section (protocol: " + device_protocols() + ")");
  if (!device.IsMap()) throw io::ConfigError(file, "device", "expected a mapping with protocol: and its keys");
  const YAML::Node protocol = device["protocol"];
  if (!protocol) throw io::ConfigError(file, "device.protocol", "missing: one of " + device_protocols());
  if (!protocol.IsScalar()) throw io::ConfigError(file, "device.protocol", "expected one of " + device_protocols());
  c.protocol = protocol.Scalar();
  c.device = device;
  check_device(device, c.protocol, c.calibration, file);
  return c;
}

}  // namespace

BridgeConfig load_bridge_config_from_string(const std::string& yaml, const std::string& file) {
  return load_document(io::load_yaml_string(yaml, file), file);
}

BridgeConfig load_bridge_config(const std::string& path) { return load_document(io::load_yaml_file(path), path); }

}  // namespace auv::bridge
