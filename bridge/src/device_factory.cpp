// The one place that knows every protocol: how its device section is read and how its device is
// made. A protocol is one row of kProtocols (its keys come from its own field list).
#include <stdexcept>

#include "auv/bridge/board_device.hpp"
#include "auv/bridge/bridge_config.hpp"
#include "auv/bridge/mavlink_device.hpp"
#include "auv/bridge/mock_device.hpp"
#include "auv/bridge/serial_link.hpp"
#include "auv/bridge/udp_link.hpp"
#include "auv/bridge/yaml_fields.hpp"

// Plugging in a protocol: include its header (and its link's), write its build_ function and add
// a row to kProtocols.

namespace auv::bridge {
namespace {

/// What one protocol does with its device section: validate it (device: nullptr) or also open it.
using Build = std::unique_ptr<ThrusterDevice> (*)(const YAML::Node& section, const Calibration& cal,
                                                   const std::string& file, bool open);

std::unique_ptr<ThrusterDevice> build_mock(const YAML::Node& section, const Calibration& cal, const std::string& file,
                                           bool open) {
  MockDeviceConfig c;
  read_fields(section, file, "device", c, {"protocol"});
  if (!open) return nullptr;
  std::array<double, kThrusters> neutral{};
  for (std::size_t i = 0; i < kThrusters; ++i) neutral[i] = cal.thrusters[i].neutral_us;
  return std::make_unique<MockDevice>(c, neutral);
}

// The link of a real device: `link: {udp: {...}}` or `link: {serial: {...}}`, read through the
// link's own field list.

std::unique_ptr<ByteLink> build_link(const YAML::Node& section, const std::string& file, bool open) {
  const YAML::Node link = section["link"];
  if (!link || !link.IsMap() || link.size() != 1)
    throw io::ConfigError(file, "device.link", "expected exactly one of udp: or serial:");
  const std::string kind = link.begin()->first.Scalar();
  if (kind == "udp") {
    UdpLinkConfig c;
    read_fields(link["udp"], file, "device.link.udp", c);
    validate(c, file, "device.link.udp");
    return open ? make_udp_link(c) : nullptr;
  }
  if (kind == "serial") {
    SerialLinkConfig c;
    read_fields(link["serial"], file, "device.link.serial", c);
    validate(c, file, "device.link.serial");
    return open ? make_serial_link(c) : nullptr;
  }
  throw io::ConfigError(file, "device.link." + kind, "unknown link (udp or serial)");
}

std::unique_ptr<ThrusterDevice> build_mavlink(const YAML::Node& section, const Calibration& cal,
                                              const std::string& file, bool open) {
  MavlinkDeviceConfig c;
  read_fields(section, file, "device", c, {"protocol", "link"});
  validate(c, file, "device");
  auto link = build_link(section, file, open);
  return open ? make_mavlink_device(c, cal, std::move(link)) : nullptr;
}

std::unique_ptr<ThrusterDevice> build_board(const YAML::Node& section, const Calibration&,
                                            const std::string& file, bool open) {
  BoardDeviceConfig c;
  read_fields(section, file, "device", c, {"protocol", "link"});
  auto link = build_link(section, file, open);
  return open ? make_board_device(c, std::move(link)) : nullptr;
}

struct Protocol {
  const char* name;
  Build build;
};

constexpr Protocol kProtocols[] = {
    {"mock", build_mock},
    {"mavlink", build_mavlink},
    {"board", build_board},
};

const Protocol* find(const std::string& name) {
  for (const Protocol& p : kProtocols)
    if (name == p.name) return &p;
  return nullptr;
}

}  // namespace

std::string device_protocols() {
  std::string s;
  for (const Protocol& p : kProtocols) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

void check_device(const YAML::Node& device, const std::string& protocol, const Calibration& calibration,
                  const std::string& file) {
  const Protocol* p = find(protocol);
  if (!p)
    throw io::ConfigError(file, "device.protocol",
                          "unknown protocol '" + protocol + "' (this build knows " + device_protocols() + ")");
  p->build(device, calibration, file, false);
}

std::unique_ptr<ThrusterDevice> make_device(const BridgeConfig& config) {
  const Protocol* p = find(config.protocol);
  if (!p) throw std::runtime_error("unknown device protocol '" + config.protocol + "'");
  return p->build(config.device, config.calibration, config.source, true);
}

}  // namespace auv::bridge
