// The bridge's configuration file (file, key, reason; unknown keys refused) and the mock device.
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "auv/bridge/bridge_config.hpp"
#include "auv/bridge/mock_device.hpp"
#include "auv/bridge/yaml_fields.hpp"

using auv::bridge::load_bridge_config_from_string;
using Catch::Matchers::Contains;

namespace {

const std::string kDir = AUV_TEST_BRIDGE_CONFIG_DIR;
// Errors name this file; its folder anchors the calibration path.
const std::string kFile = kDir + "/test-bridge.yaml";

auv::io::ConfigError error_of(const std::string& yaml) {
  try {
    load_bridge_config_from_string(yaml, kFile);
  } catch (const auv::io::ConfigError& e) {
    return e;
  }
  FAIL("accepted:\n" << yaml);
  throw;  // not reached
}

const std::string kGood = "calibration: t200.yaml\ncommand_timeout_s: 0.2\nrate_hz: 40\ndevice:\n  protocol: mock\n";

}  // namespace

TEST_CASE("bridge config: the shipped mock config loads, with its calibration relative to the file") {
  const auto c = auv::bridge::load_bridge_config(kDir + "/mock.yaml");
  CHECK(c.protocol == "mock");
  CHECK(c.params.rate_hz == 50.0);
  CHECK(c.params.command_timeout_s == 0.1);
  CHECK(c.calibration.thrusters[0].max_us == 1900.0);
  CHECK_THAT(c.calibration.source, Contains("t200.yaml"));
  auto dev = auv::bridge::make_device(c);
  REQUIRE(dev);
  CHECK_THAT(dev->describe(), Contains("mock"));
}

TEST_CASE("bridge config: values given are taken, defaults otherwise") {
  const auto c = load_bridge_config_from_string(kGood, kFile);
  CHECK(c.params.command_timeout_s == 0.2);
  CHECK(c.params.rate_hz == 40.0);
  const auto d = load_bridge_config_from_string("calibration: t200.yaml\ndevice: {protocol: mock}\n", kFile);
  CHECK(d.params.command_timeout_s == auv::io::StackParams{}.command_timeout_s);
}

TEST_CASE("bridge config: refusals name the file, the key and the reason") {
  struct Case {
    std::string yaml, key, reason;
  };
  const Case cases[] = {
      {"command_timeout_s: 0.1\ndevice: {protocol: mock}\n", "calibration", "missing"},
      {kGood + "rate: 3\n", "rate", "unknown key"},
      {"calibration: t200.yaml\nrate_hz: 0\ndevice: {protocol: mock}\n", "rate_hz", "within [1, 1000] Hz"},
      {"calibration: t200.yaml\nrate_hz: .nan\ndevice: {protocol: mock}\n", "rate_hz", "finite"},
      {"calibration: t200.yaml\ncommand_timeout_s: -1\ndevice: {protocol: mock}\n", "command_timeout_s", "within (0, 3600] s"},
      {"calibration: t200.yaml\ncommand_timeout_s:\ndevice: {protocol: mock}\n", "command_timeout_s", "no value"},
      {"calibration: nowhere.yaml\ndevice: {protocol: mock}\n", "calibration", "cannot open"},
      {"calibration: t200.yaml\n", "device", "missing"},
      {"calibration: t200.yaml\ndevice: mock\n", "device", "mapping"},
      {"calibration: t200.yaml\ndevice: {silent_after_s: 1}\n", "device.protocol", "missing"},
      {"calibration: t200.yaml\ndevice: {protocol: can}\n", "device.protocol", "unknown protocol 'can'"},
      {"calibration: t200.yaml\ndevice: {protocol: mock, silent: 1}\n", "device.silent", "unknown key"},
      {"calibration: t200.yaml\ndevice: {protocol: mock, silent_after_s: -2}\n", "device.silent_after_s", "within [0, 86400] s"},
      {"calibration: t200.yaml\ndevice: {protocol: mock, silent_for_s: x}\n", "device.silent_for_s", "expected a number"},
  };
  for (const Case& c : cases) {
    INFO(c.yaml);
    const auto e = error_of(c.yaml);
    CHECK(e.file() == kFile);
    CHECK(e.key() == c.key);
    CHECK_THAT(e.reason(), Contains(c.reason));
  }
}

TEST_CASE("bridge config: a calibration file that cannot be read is named under the key pointing at it") {
  const std::string path = std::string(AUV_TEST_BRIDGE_CONFIG_DIR) + "/t200.yaml";
  const auto e = error_of("calibration: " + path + "x\ndevice: {protocol: mock}\n");
  CHECK(e.key() == "calibration");
  CHECK_THAT(e.reason(), Contains(path + "x"));
}

TEST_CASE("mock device: reports what it was sent, alive, silent when told, and after its scripted delay") {
  std::array<double, auv::kThrusters> neutral;
  neutral.fill(1500.0);
  auv::bridge::MockDevice m({}, neutral);
  CHECK(m.alive(0));
  CHECK_FALSE(m.feedback().last_heard_ns);
  std::array<double, auv::kThrusters> w = neutral;
  w[2] = 1650.0;
  CHECK(m.send(w, 10));
  CHECK(*m.feedback().thrusters[2].output_us == 1650.0);
  CHECK(*m.feedback().thrusters[2].alive);
  CHECK_FALSE(m.feedback().thrusters[2].rpm);  // a mock measures nothing
  CHECK(*m.feedback().last_heard_ns == 10);
  m.set_silent(true);
  CHECK_FALSE(m.alive(20));
  w[2] = 1700.0;
  m.send(w, 20);
  CHECK(*m.feedback().thrusters[2].output_us == 1650.0);  // nothing came back
  m.set_silent(false);
  CHECK(m.alive(30));

  auv::bridge::MockDeviceConfig c;
  c.silent_after_s = 1.0;
  c.silent_for_s = 0.5;
  auv::bridge::MockDevice s(c, neutral);
  s.send(neutral, 0);
  CHECK(s.alive(5'000'000'000));  // neutral sends do not start the clock
  s.send(w, 1'000'000'000);       // the first non-neutral send: silent from 2 s to 2.5 s
  CHECK(s.alive(1'999'000'000));
  CHECK_FALSE(s.alive(2'000'000'000));
  CHECK_FALSE(s.alive(2'499'000'000));
  CHECK(s.alive(2'500'000'000));
  CHECK_THAT(s.describe(), Contains("silent 1 s") && Contains("for 0.5 s"));
}

namespace {
enum class Colour { kRed, kBlue };
constexpr std::array<auv::EnumName<Colour>, 2> kColourNames{{{Colour::kRed, "red"}, {Colour::kBlue, "blue"}}};
constexpr const auto& enum_names(Colour) { return kColourNames; }

/// A protocol section of the kinds the devices define: whole numbers, per-thruster lists, enums, strings.
struct ProtocolKeys {
  int id = 1;
  std::array<int, 3> channel{1, 2, 3};
  Colour colour = Colour::kRed;
  std::string port = "/dev/null";
};
template <class V>
void visit_fields(V& v, ProtocolKeys& c) {
  v.field(auv::io::Field{"id", "", auv::io::within(1, 255), "an id"}, c.id);
  v.field(auv::io::Field{"channel", "", auv::io::within(1, 18), "per output"}, c.channel);
  v.field(auv::io::Field{"colour", "", auv::io::any_number(), "a choice"}, c.colour);
  v.field(auv::io::Field{"port", "", auv::io::any_number(), "a path"}, c.port);
}

std::string read_error(const std::string& yaml) {
  ProtocolKeys k;
  try {
    auv::bridge::read_fields(YAML::Load(yaml), "p.yaml", "device", k, {"protocol"});
  } catch (const auv::io::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("bridge config: the field reader takes what protocol sections hold, and refuses the rest by key") {
  ProtocolKeys k;
  auv::bridge::read_fields(YAML::Load("{protocol: x, id: 7, channel: [4, 5, 18], colour: blue, port: /dev/ttyS1}"),
                           "p.yaml", "device", k, {"protocol"});
  CHECK(k.id == 7);
  CHECK(k.channel == std::array<int, 3>{4, 5, 18});
  CHECK(k.colour == Colour::kBlue);
  CHECK(k.port == "/dev/ttyS1");
  CHECK_THAT(read_error("{id: 2.5}"), Contains("device.id: expected a whole number"));
  CHECK_THAT(read_error("{id: 256}"), Contains("device.id: must be within [1, 255]"));
  CHECK_THAT(read_error("{channel: [1, 2]}"), Contains("device.channel: expected a list of 3 values"));
  CHECK_THAT(read_error("{channel: [1, 19, 2]}"), Contains("device.channel[1]: must be within [1, 18]"));
  CHECK_THAT(read_error("{colour: green}"), Contains("device.colour: expected one of red, blue, got 'green'"));
  CHECK_THAT(read_error("{port: [a]}"), Contains("device.port: expected a string"));
  CHECK_THAT(read_error("{baud: 9600}"), Contains("device.baud: unknown key"));
}
