#pragma once
/// A Foxglove WebSocket protocol server (subprotocol foxglove.websocket.v1,
/// https://github.com/foxglove/ws-protocol/blob/main/docs/spec.md) that also serves a folder of
/// static files over HTTP on the same port (the built-in dashboard). Plain POSIX sockets, no DDS:
/// the process that owns it feeds it samples. One background thread does all socket I/O; publish()
/// only copies into per-client queues and never blocks. A client that cannot keep up is sent the
/// newest message of each channel it subscribed to and the rest is dropped (counted), so a slow
/// viewer never slows the recorder or the control loop.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace auv::live {

/// A channel the server advertises (the same channels and schemas as the MCAP recording).
struct Channel {
  std::uint32_t id = 0;               ///< channel id, unique in this server
  std::string topic;                  ///< e.g. "auv_VehicleState"
  std::string encoding = "json";      ///< message encoding
  std::string schema_name;            ///< e.g. "auv_msgs::VehicleState"
  std::string schema;                 ///< the schema text (JSON Schema)
  std::string schema_encoding = "jsonschema";  ///< how schema is written
};

/// A channel a client advertised and published on (clientPublish capability).
struct ClientMessage {
  std::uint32_t client_id = 0;   ///< the connection it came from
  std::string topic;             ///< the topic the client advertised
  std::string encoding;          ///< its encoding (e.g. "json")
  std::string payload;           ///< the message bytes
};

/// Where and how to serve.
struct ServerOptions {
  std::string address = "127.0.0.1";      ///< bind address (loopback by default)
  std::uint16_t port = 8765;               ///< TCP port (0: any free port, see port())
  std::string name = "auv-live";           ///< serverInfo name
  std::string static_dir;                  ///< files served over HTTP GET ("" : none); "/" → index.html
  std::size_t max_queue_bytes = 4u << 20;  ///< per client; beyond it only the newest per channel is kept
  std::size_t max_clients = 16;            ///< connections beyond this are refused
};

/// Counters for logs and tests.
struct ServerStats {
  std::uint64_t clients_connected = 0;   ///< connections accepted so far
  std::uint64_t clients_now = 0;         ///< open WebSocket sessions
  std::uint64_t messages_sent = 0;       ///< MessageData frames sent
  std::uint64_t messages_dropped = 0;    ///< MessageData dropped for slow clients
  std::uint64_t client_messages = 0;     ///< client-published messages received
  std::uint64_t protocol_errors = 0;     ///< malformed frames or requests (answered with a status, or closed)
  std::uint64_t http_requests = 0;       ///< plain HTTP requests served
};

/// The server. Thread-safe: publish(), advertise(), send_status() and stats() may be called from
/// any thread while the I/O thread runs.
class FoxgloveServer {
 public:
  /// Called on the I/O thread for each message a client publishes; keep it short (queue the work).
  using ClientMessageHandler = std::function<void(const ClientMessage&)>;

  FoxgloveServer();
  ~FoxgloveServer();  ///< stop()
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// Binds and starts the I/O thread. Returns false and sets *error (naming address:port and the
  /// reason) when the socket cannot be bound.
  bool start(const ServerOptions& options, std::string* error);
  /// Closes every connection and joins the I/O thread.
  void stop();
  /// The bound port (useful with port 0).
  std::uint16_t port() const;
  /// Sets the channels advertised to every client (now and on connect); channels no longer listed
  /// are unadvertised.
  void advertise(const std::vector<Channel>& channels);
  /// Accepts client publications (advertises the clientPublish capability) and calls handler.
  void on_client_message(ClientMessageHandler handler);
  /// Queues one message for every client subscribed to channel_id; log_time in ns. Never blocks.
  void publish(std::uint32_t channel_id, std::uint64_t log_time_ns, std::string_view payload);
  /// Whether any client is subscribed to channel_id (so the caller can skip encoding).
  bool has_subscribers(std::uint32_t channel_id) const;
  /// Sends a status message (level 0 info, 1 warning, 2 error) to one client, or to all with client_id 0.
  void send_status(std::uint32_t client_id, int level, const std::string& message);
  /// Counters so far.
  ServerStats stats() const;
  /// Key/values sent in serverInfo.metadata (e.g. "auv.faults"); sent to clients that connect
  /// later, and serverInfo is sent again (same sessionId) to every connected client.
  void set_metadata(const std::map<std::string, std::string>& metadata);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auv::live
