#include <stdexcept>

#include "auv/io/json.hpp"
#include "auv/record/run_recording.hpp"

namespace auv::record {
namespace {

constexpr std::size_t kRefusalsKept = 10;

// The vector of contents that holds topic Msg's samples.
template <class Msg>
auto& samples_of(RunContents& c) {
  if constexpr (std::is_same_v<Msg, auv_msgs_VehicleState>) return c.states;
  else if constexpr (std::is_same_v<Msg, auv_msgs_ThrusterCommand>) return c.commands;
  else if constexpr (std::is_same_v<Msg, auv_msgs_ThrusterStatus>) return c.thruster;
  else if constexpr (std::is_same_v<Msg, auv_msgs_ControllerStatus>) return c.controller;
  else if constexpr (std::is_same_v<Msg, auv_msgs_FaultCommand>) return c.faults;
  else return c.health;
}

}  // namespace

const RunAttachment* RunContents::attachment(const std::string& name) const {
  for (const RunAttachment& a : attachments)
    if (a.name == name) return &a;
  return nullptr;
}

RunContents read_run_recording(const std::string& path) {
  McapFile file = read_mcap(path);
  RunContents c;
  c.report = file.report;
  c.messages = file.messages.size();
  // Channel id → topic index, checked against what a run records.
  std::map<std::uint16_t, std::size_t> topic_of;
  const std::vector<RunChannel> expected = run_channels();
  for (const auto& [id, ch] : file.channels) {
    std::size_t found = expected.size();
    for (const RunChannel& e : expected)
      if (e.topic == ch.topic) found = e.id;
    if (found == expected.size() || ch.message_encoding != kMessageEncoding)
      throw std::runtime_error(path + ": channel " + std::to_string(id) + " (" + ch.topic + ", " + ch.message_encoding +
                               ") is not a topic of a run's recording");
    topic_of[id] = found;
  }
  for (McapAttachment& a : file.attachments) c.attachments.push_back({a.name, a.media_type, std::move(a.data)});
  for (const McapMetadata& m : file.metadata)
    if (m.name == "run" && m.values.count("source")) c.source = m.values.at("source");
  for (const McapMessage& m : file.messages) {
    const auto t = topic_of.find(m.channel_id);
    std::string why;
    bool ok = false;
    if (t == topic_of.end()) {
      why = "no channel " + std::to_string(m.channel_id);
    } else if (auto v = io::json::parse(m.data, &why)) {
      for_each_run_topic([&](auto msg, std::size_t i) {
        using Msg = decltype(msg);
        if (i != t->second) return;
        if (auto s = dds::from_json<Msg>(*v, &why)) {
          auto& vec = samples_of<Msg>(c);
          c.order.emplace_back(static_cast<std::uint8_t>(i), static_cast<std::uint32_t>(vec.size()));
          vec.push_back(std::move(*s));
          ok = true;
        }
      });
    }
    if (ok) continue;
    ++c.refused;
    if (c.refusals.size() < kRefusalsKept)
      c.refusals.push_back((t == topic_of.end() ? std::string("?") : expected[t->second].topic) + " #" +
                           std::to_string(m.sequence) + ": " + why);
  }
  return c;
}

}  // namespace auv::record
