// live_test_server: FoxgloveServer for the reference-client test (tests/live/peer/run_peer.sh).
// Serves --static-dir, advertises three JSON channels with JSON schemas, waits until a client has
// subscribed to all three, then publishes --messages messages per channel at --rate Hz (0: as fast
// as it can). Prints each client-published message ("client message TOPIC ENCODING PAYLOAD") and
// answers it with a status naming the payload. Its port goes to --port-file once it listens.
// Runs until SIGINT/SIGTERM, then prints its counters.
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auv/io/cli.hpp"
#include "auv/live/foxglove_server.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::vector<auv::live::Channel> channels() {
  auto channel = [](std::uint32_t id, const char* topic, const char* schema_name, const char* schema) {
    auv::live::Channel c;
    c.id = id;
    c.topic = topic;
    c.schema_name = schema_name;
    c.schema = schema;
    return c;
  };
  return {
      channel(1, "auv_VehicleState", "auv_msgs::VehicleState",
              R"({"type":"object","properties":{"seq":{"type":"integer"},"t":{"type":"number"},)"
              R"("depth":{"type":"number"},"armed":{"type":"boolean"},"mode":{"type":"string"},)"
              R"("q":{"type":"array","items":{"type":"number"}}},"required":["seq","t","depth","armed","mode","q"]})"),
      channel(2, "auv_ThrusterCommand", "auv_msgs::ThrusterCommand",
              R"({"type":"object","properties":{"seq":{"type":"integer"},"t":{"type":"number"},)"
              R"("thrust":{"type":"array","items":{"type":"number"}},"names":{"type":"array","items":{"type":"string"}}},)"
              R"("required":["seq","t","thrust","names"]})"),
      channel(3, "auv_Faults", "auv_msgs::Faults",
              R"({"type":"object","properties":{"seq":{"type":"integer"},"t":{"type":"number"},)"
              R"("active":{"type":"array","items":{"type":"object","properties":{"id":{"type":"integer"},)"
              R"("name":{"type":"string"},"cleared":{"type":["number","null"]}},"required":["id","name","cleared"]}}},)"
              R"("required":["seq","t","active"]})"),
  };
}

/// The payload of message seq on channel (matching its schema); t = seq·10 ms, the log time.
std::string payload(std::uint32_t channel, int seq) {
  const std::string head = "{\"seq\":" + std::to_string(seq) + ",\"t\":" + std::to_string(seq * 0.01);
  switch (channel) {
    case 1: return head + ",\"depth\":" + std::to_string(1.0 + seq * 1e-3) + ",\"armed\":true,\"mode\":\"hold\",\"q\":[1,0,0,0]}";
    case 2: return head + ",\"thrust\":[0.5,-0.25,0,1],\"names\":[\"t1\",\"t2\",\"t3\",\"t4\"]}";
    default:
      return head + ",\"active\":[{\"id\":3,\"name\":\"thruster_3_lost\",\"cleared\":null},"
                    "{\"id\":1,\"name\":\"dvl_dropout\",\"cleared\":" + std::to_string(seq * 0.01) + "}]}";
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"FoxgloveServer for the reference-client test: three JSON channels, a static folder"};
  std::string port_file, static_dir;
  int messages = 200;
  double rate = 200.0;
  app.add_option("--port-file", port_file, "file the bound port is written to")->required();
  app.add_option("--static-dir", static_dir, "folder served over HTTP")->required()->check(CLI::ExistingDirectory);
  app.add_option("--messages", messages, "messages per channel")->check(auv::io::cli::range(1, 1e9));
  app.add_option("--rate", rate, "messages per second per channel (0: as fast as possible)")
      ->check(auv::io::cli::non_negative());
  if (const auto status = auv::io::cli::parse(app, argc, argv)) return *status;

  auv::live::FoxgloveServer server;
  const auto list = channels();
  server.advertise(list);
  server.set_metadata({{"auv.faults", "thruster_3_lost"}});
  server.on_client_message([&server](const auv::live::ClientMessage& m) {
    std::printf("client message %s %s %s\n", m.topic.c_str(), m.encoding.c_str(), m.payload.c_str());
    std::fflush(stdout);
    server.send_status(m.client_id, 0, "received " + m.payload);
  });
  auv::live::ServerOptions options;
  options.port = 0;
  options.static_dir = static_dir;
  std::string error;
  if (!server.start(options, &error)) {
    spdlog::error("{}", error);
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  {
    const std::string tmp = port_file + ".tmp";
    std::ofstream(tmp) << server.port() << "\n";
    std::rename(tmp.c_str(), port_file.c_str());  // appears whole
  }
  std::printf("listening on %u\n", server.port());
  std::fflush(stdout);

  const auto all_subscribed = [&] {
    for (const auto& c : list)
      if (!server.has_subscribers(c.id)) return false;
    return true;
  };
  while (!g_stop && !all_subscribed()) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const auto start = std::chrono::steady_clock::now();
  const auto period = rate > 0 ? std::chrono::duration<double>(1.0 / rate) : std::chrono::duration<double>(0);
  for (int seq = 0; seq < messages && !g_stop; ++seq) {
    if (rate > 0) std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * seq));
    for (const auto& c : list) server.publish(c.id, static_cast<std::uint64_t>(seq) * 10'000'000u, payload(c.id, seq));
  }
  if (!g_stop) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("published %d per channel in %.3f s\n", messages, s);
    std::fflush(stdout);
  }
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  server.stop();
  const auto st = server.stats();
  std::printf("stats clients_connected=%llu messages_sent=%llu messages_dropped=%llu client_messages=%llu "
              "protocol_errors=%llu http_requests=%llu\n",
              static_cast<unsigned long long>(st.clients_connected), static_cast<unsigned long long>(st.messages_sent),
              static_cast<unsigned long long>(st.messages_dropped), static_cast<unsigned long long>(st.client_messages),
              static_cast<unsigned long long>(st.protocol_errors), static_cast<unsigned long long>(st.http_requests));
  return 0;
}
