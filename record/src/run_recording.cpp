#include "auv/record/run_recording.hpp"

#include <cmath>

namespace auv::record {

std::vector<RunChannel> run_channels() {
  std::vector<RunChannel> out;
  for_each_run_topic([&](auto m, std::size_t i) {
    using Msg = decltype(m);
    out.push_back({static_cast<std::uint16_t>(i), dds::MsgDesc<Msg>::kTopic, dds::schema_name<Msg>(),
                   dds::json_schema<Msg>()});
  });
  return out;
}

std::uint64_t sim_time_ns(double sim_time_s) {
  if (!(sim_time_s > 0.0)) return 0;  // NaN and negatives too
  return static_cast<std::uint64_t>(std::llround(sim_time_s * 1e9));
}

void RunRecording::open(const std::string& path, const std::string& source,
                        const std::vector<RunAttachment>& attachments, const McapWriterOptions& options) {
  McapWriterOptions o = options;
  o.profile = kRunProfile;
  writer_.open(path, o);
  for (const RunChannel& c : run_channels()) {
    const std::uint16_t schema = writer_.add_schema(c.schema_name, kSchemaEncoding, c.schema);
    channel_[c.id] = writer_.add_channel(schema, c.topic, kMessageEncoding);
  }
  sequence_.fill(0);
  writer_.add_metadata({"run", {{"source", source}}});
  for (const RunAttachment& a : attachments) writer_.add_attachment({0, 0, a.name, a.media_type, a.data});
}

void RunRecording::write_encoded(std::size_t topic, double sim_time_s, std::int64_t wall_ns) {
  writer_.write(channel_[topic], ++sequence_[topic], sim_time_ns(sim_time_s),
                wall_ns > 0 ? static_cast<std::uint64_t>(wall_ns) : 0, buffer_);
}

void RunRecording::flush() { writer_.flush(); }
void RunRecording::end_chunk() { writer_.end_chunk(); }

void RunRecording::close() { writer_.close(); }

}  // namespace auv::record
