#pragma once
/// MAVLink 2 for the hardware bridge, written from the published specification
/// (mavlink.io "Packet Serialization" and common.xml / minimal.xml): frames, CRC-16/MCRF4XX with
/// each message's CRC_EXTRA, trailing-zero truncation, a streaming parser and sequence tracking.
/// Only the messages the bridge needs. No allocation and no exceptions in encode, decode or parse.
///
/// Each message lists its fields ONCE, in wire order, in visit(): encoding, decoding, the payload
/// lengths and the CRC_EXTRA (computed at compile time from the names and types, as mavgen does)
/// are all derived from that list. Wire order is MAVLink's: base fields sorted by element size,
/// largest first (stable), then the extension fields in their XML order.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <tuple>
#include <type_traits>
#include <variant>

#include "auv/bridge/stream_buffer.hpp"

namespace auv::bridge::mavlink {

inline constexpr std::uint8_t kStx = 0xFD;               ///< MAVLink 2 start-of-frame marker
inline constexpr std::size_t kHeaderBytes = 10;          ///< STX, len, flags ×2, seq, sysid, compid, msgid ×3
inline constexpr std::size_t kChecksumBytes = 2;         ///< CRC-16, little-endian
inline constexpr std::size_t kSignatureBytes = 13;       ///< link id, 48-bit timestamp, 48-bit signature
inline constexpr std::size_t kMaxPayload = 255;          ///< the len byte's limit
inline constexpr std::size_t kMaxFrame = kHeaderBytes + kMaxPayload + kChecksumBytes + kSignatureBytes;
inline constexpr std::uint8_t kIncompatSigned = 0x01;    ///< the only incompat flag MAVLink 2 defines
inline constexpr std::uint16_t kCrcInit = 0xFFFF;        ///< CRC-16/MCRF4XX initial value

/// One byte into CRC-16/MCRF4XX (the "X.25" CRC of MAVLink: poly 0x1021 reflected, init 0xFFFF).
constexpr std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) noexcept {
  std::uint8_t t = static_cast<std::uint8_t>(byte ^ (crc & 0xFF));
  t = static_cast<std::uint8_t>(t ^ (t << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (t << 8) ^ (t << 3) ^ (t >> 4));
}

/// CRC-16/MCRF4XX of n bytes, continuing from crc.
constexpr std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc = kCrcInit) noexcept {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

/// Where a frame comes from and its place in that sender's sequence.
struct Header {
  std::uint8_t seq = 0;        ///< sender's frame counter (wraps at 256)
  std::uint8_t sysid = 0;      ///< sending system (vehicle, GCS, companion computer)
  std::uint8_t compid = 0;     ///< sending component within the system
  std::uint8_t incompat = 0;   ///< incompatibility flags (0x01: signed)
  std::uint8_t compat = 0;     ///< compatibility flags (none defined; ignored)
  std::uint32_t msgid = 0;     ///< 24-bit message id
};

/// A frame as received: its header, the payload length on the wire and the payload
/// zero-extended to kMaxPayload (MAVLink 2 receivers restore truncated trailing zeros).
struct Frame {
  Header header;                                  ///< as sent
  std::uint8_t len = 0;                           ///< payload bytes on the wire
  std::array<std::uint8_t, kMaxPayload> payload{};  ///< bytes past len are zero
};

/// The bytes of one encoded frame (no allocation).
struct EncodedFrame {
  std::array<std::uint8_t, kMaxFrame> bytes{};  ///< frame bytes, first `size` valid
  std::size_t size = 0;                         ///< frame length in bytes
  const std::uint8_t* data() const noexcept { return bytes.data(); }
};

/// Marks a field of a message extension (MAVLink 2 only, not part of CRC_EXTRA).
inline constexpr bool kExtension = true;

// ------------------------------------------------------------------------------------- messages

/// HEARTBEAT (0): who the sender is and what state it is in (minimal.xml).
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr const char* kName = "HEARTBEAT";
  std::uint32_t custom_mode = 0;     ///< autopilot-specific mode
  std::uint8_t type = 0;             ///< MAV_TYPE (18: ONBOARD_CONTROLLER, 12: SUBMARINE)
  std::uint8_t autopilot = 0;        ///< MAV_AUTOPILOT (8: INVALID for a non-autopilot)
  std::uint8_t base_mode = 0;        ///< MAV_MODE_FLAG bits (0x80: armed)
  std::uint8_t system_status = 0;    ///< MAV_STATE (4: ACTIVE)
  std::uint8_t mavlink_version = 3;  ///< protocol version; the XML type uint8_t_mavlink_version, always 3
  template <class V, class M>
  static constexpr void visit(V& v, M& m) {
    v.field("custom_mode", m.custom_mode);
    v.field("type", m.type);
    v.field("autopilot", m.autopilot);
    v.field("base_mode", m.base_mode);
    v.field("system_status", m.system_status);
    v.field("mavlink_version", m.mavlink_version);
  }
};

/// Names of numbered fields ("servo1_raw"…): MAVLink spells each as its own field.
inline constexpr std::array<const char*, 16> kServoRawNames = {
    "servo1_raw",  "servo2_raw",  "servo3_raw",  "servo4_raw",  "servo5_raw",  "servo6_raw",
    "servo7_raw",  "servo8_raw",  "servo9_raw",  "servo10_raw", "servo11_raw", "servo12_raw",
    "servo13_raw", "servo14_raw", "servo15_raw", "servo16_raw"};
inline constexpr std::array<const char*, 18> kChanRawNames = {
    "chan1_raw",  "chan2_raw",  "chan3_raw",  "chan4_raw",  "chan5_raw",  "chan6_raw",
    "chan7_raw",  "chan8_raw",  "chan9_raw",  "chan10_raw", "chan11_raw", "chan12_raw",
    "chan13_raw", "chan14_raw", "chan15_raw", "chan16_raw", "chan17_raw", "chan18_raw"};

/// SERVO_OUTPUT_RAW (36): the PWM the autopilot's outputs really carry (µs), 8 per port;
/// servo9..16 are the MAVLink 2 extension.
struct ServoOutputRaw {
  static constexpr std::uint32_t kId = 36;
  static constexpr const char* kName = "SERVO_OUTPUT_RAW";
  std::uint32_t time_usec = 0;              ///< autopilot time since boot (µs, wraps)
  std::array<std::uint16_t, 16> servo_raw{};  ///< servo1..16 output (µs); 0 = unused
  std::uint8_t port = 0;                    ///< which group of 8 outputs (0: MAIN)
  template <class V, class M>
  static constexpr void visit(V& v, M& m) {
    v.field("time_usec", m.time_usec);
    for (std::size_t i = 0; i < 8; ++i) v.field(kServoRawNames[i], m.servo_raw[i]);
    v.field("port", m.port);
    for (std::size_t i = 8; i < 16; ++i) v.field(kServoRawNames[i], m.servo_raw[i], kExtension);
  }
};

/// RC_CHANNELS_OVERRIDE (70): a PWM width (µs) per RC channel; ArduSub passes it through to the
/// outputs whose SERVOn_FUNCTION is RCINn. The two "do nothing" values differ by channel group.
struct RcChannelsOverride {
  static constexpr std::uint32_t kId = 70;
  static constexpr const char* kName = "RC_CHANNELS_OVERRIDE";
  static constexpr std::uint16_t kIgnore1to8 = 0xFFFF;    ///< chan1..8: ignore (0 releases to RC)
  static constexpr std::uint16_t kIgnore9to18 = 0;        ///< chan9..18: ignore (also 0xFFFF)
  static constexpr std::uint16_t kRelease9to18 = 0xFFFE;  ///< chan9..18: release back to RC
  /// chan1..18 (µs); by default every channel is ignored (0 in 9..18 lets the payload truncate).
  std::array<std::uint16_t, 18> chan_raw = {kIgnore1to8, kIgnore1to8, kIgnore1to8, kIgnore1to8,
                                            kIgnore1to8, kIgnore1to8, kIgnore1to8, kIgnore1to8};
  std::uint8_t target_system = 0;     ///< autopilot's system id
  std::uint8_t target_component = 0;  ///< autopilot's component id (0: all)
  template <class V, class M>
  static constexpr void visit(V& v, M& m) {
    for (std::size_t i = 0; i < 8; ++i) v.field(kChanRawNames[i], m.chan_raw[i]);
    v.field("target_system", m.target_system);
    v.field("target_component", m.target_component);
    for (std::size_t i = 8; i < 18; ++i) v.field(kChanRawNames[i], m.chan_raw[i], kExtension);
  }
};

/// SET_ACTUATOR_CONTROL_TARGET (139): eight normalised controls (-1..1) of one mixer group, for
/// autopilots that still accept it (PX4 before v1.14).
struct SetActuatorControlTarget {
  static constexpr std::uint32_t kId = 139;
  static constexpr const char* kName = "SET_ACTUATOR_CONTROL_TARGET";
  std::uint64_t time_usec = 0;         ///< sender's timestamp (µs)
  std::array<float, 8> controls{};     ///< normalised actuator controls (-1..1; 0..1 for unipolar)
  std::uint8_t group_mlx = 0;          ///< mixer group (0: flight control)
  std::uint8_t target_system = 0;      ///< autopilot's system id
  std::uint8_t target_component = 0;   ///< autopilot's component id
  template <class V, class M>
  static constexpr void visit(V& v, M& m) {
    v.field("time_usec", m.time_usec);
    v.field("controls", m.controls);
    v.field("group_mlx", m.group_mlx);
    v.field("target_system", m.target_system);
    v.field("target_component", m.target_component);
  }
};

/// Every message this codec knows.
using Message = std::variant<Heartbeat, ServoOutputRaw, RcChannelsOverride, SetActuatorControlTarget>;

// ------------------------------------------------------------------------------ derived from visit

namespace detail {

template <class T>
struct Wire;  // the MAVLink type name and size of a field's element type
template <>
struct Wire<std::uint8_t> { static constexpr const char* kType = "uint8_t"; };
template <>
struct Wire<std::uint16_t> { static constexpr const char* kType = "uint16_t"; };
template <>
struct Wire<std::uint32_t> { static constexpr const char* kType = "uint32_t"; };
template <>
struct Wire<std::uint64_t> { static constexpr const char* kType = "uint64_t"; };
template <>
struct Wire<float> { static constexpr const char* kType = "float"; };

template <class T>
struct Element { using Type = T; static constexpr std::size_t kCount = 0; };  // kCount 0: not an array
template <class T, std::size_t N>
struct Element<std::array<T, N>> { using Type = T; static constexpr std::size_t kCount = N; };

/// Walks a field list collecting the CRC_EXTRA seed and the payload lengths.
struct Layout {
  std::uint16_t crc = kCrcInit;
  std::size_t base_bytes = 0;  ///< payload bytes without extensions (MAVLink 1 length)
  std::size_t all_bytes = 0;   ///< with extensions (the most a MAVLink 2 payload carries)
  constexpr void text(const char* s) {
    for (; *s; ++s) crc = crc_accumulate(static_cast<std::uint8_t>(*s), crc);
    crc = crc_accumulate(static_cast<std::uint8_t>(' '), crc);
  }
  template <class T>
  constexpr void field(const char* name, const T&, bool extension = false) {
    using E = Element<T>;
    const std::size_t bytes = sizeof(typename E::Type) * (E::kCount ? E::kCount : 1);
    all_bytes += bytes;
    if (extension) return;
    base_bytes += bytes;
    text(Wire<typename E::Type>::kType);
    text(name);
    if (E::kCount) crc = crc_accumulate(static_cast<std::uint8_t>(E::kCount), crc);
  }
};

template <class M>
constexpr Layout layout() {
  Layout l;
  l.text(M::kName);
  M m{};
  M::visit(l, m);
  return l;
}

}  // namespace detail

/// CRC_EXTRA of message M: the CRC of its name and base fields' types and names, folded to a byte.
template <class M>
constexpr std::uint8_t crc_extra() {
  constexpr std::uint16_t c = detail::layout<M>().crc;
  return static_cast<std::uint8_t>((c & 0xFF) ^ (c >> 8));
}
/// Payload bytes of M without its extensions.
template <class M>
constexpr std::size_t base_length() { return detail::layout<M>().base_bytes; }
/// Payload bytes of M with its extensions (before truncation).
template <class M>
constexpr std::size_t max_length() { return detail::layout<M>().all_bytes; }

/// What the parser needs to know of a message id.
struct MessageInfo {
  std::uint32_t id;        ///< message id
  std::uint8_t crc_extra;  ///< CRC_EXTRA seed
  std::size_t max_length;  ///< payload bytes with extensions
  const char* name;        ///< XML name
};

/// The message id's entry, or empty when this codec does not know it.
std::optional<MessageInfo> message_info(std::uint32_t msgid) noexcept;

namespace detail {

/// Writes fields little-endian into a payload buffer.
struct Writer {
  std::uint8_t* out;
  std::size_t at = 0;
  template <class T>
  void put(T v) {
    if constexpr (std::is_same_v<T, float>) {
      std::uint32_t u = 0;
      std::memcpy(&u, &v, sizeof u);
      put(u);
    } else {
      for (std::size_t i = 0; i < sizeof(T); ++i) out[at++] = static_cast<std::uint8_t>(v >> (8 * i));
    }
  }
  template <class T>
  void field(const char*, const T& v, bool = false) {
    if constexpr (Element<T>::kCount > 0) {
      for (const auto& e : v) put(e);
    } else {
      put(v);
    }
  }
};

/// Reads fields little-endian from a zero-extended payload.
struct Reader {
  const std::uint8_t* in;
  std::size_t at = 0;
  template <class T>
  void get(T& v) {
    if constexpr (std::is_same_v<T, float>) {
      std::uint32_t u = 0;
      get(u);
      std::memcpy(&v, &u, sizeof v);
    } else {
      std::uint64_t x = 0;
      for (std::size_t i = 0; i < sizeof(T); ++i) x |= static_cast<std::uint64_t>(in[at++]) << (8 * i);
      v = static_cast<T>(x);
    }
  }
  template <class T>
  void field(const char*, T& v, bool = false) {
    if constexpr (Element<T>::kCount > 0) {
      for (auto& e : v) get(e);
    } else {
      get(v);
    }
  }
};

/// Builds a frame around payload bytes [0, full) (truncating trailing zeros, keeping at least one).
EncodedFrame finish_frame(const Header& header, std::uint8_t crc_extra, const std::uint8_t* payload,
                          std::size_t full) noexcept;

}  // namespace detail

/// The frame that carries msg, from (sysid, compid) with sequence number seq: MAVLink 2, unsigned,
/// payload truncated of its trailing zeros.
template <class M>
EncodedFrame encode(const M& msg, std::uint8_t sysid, std::uint8_t compid, std::uint8_t seq) noexcept {
  std::array<std::uint8_t, max_length<M>()> payload{};
  detail::Writer w{payload.data()};
  M::visit(w, msg);
  Header h;
  h.seq = seq;
  h.sysid = sysid;
  h.compid = compid;
  h.msgid = M::kId;
  return detail::finish_frame(h, crc_extra<M>(), payload.data(), payload.size());
}

/// The message a frame carries when it is an M; empty for another id.
template <class M>
std::optional<M> decode(const Frame& frame) noexcept {
  if (frame.header.msgid != M::kId) return std::nullopt;
  M m{};
  detail::Reader r{frame.payload.data()};
  M::visit(r, m);
  return m;
}

/// The message a frame carries; empty for an id this codec does not know.
std::optional<Message> decode(const Frame& frame) noexcept;

// ------------------------------------------------------------------------------ streaming parser

/// What the parser has seen since it was made (every refused frame counted once).
struct ParserStats {
  std::uint64_t frames = 0;          ///< frames delivered (CRC good, known id, unsigned)
  std::uint64_t bad_crc = 0;         ///< checksum wrong: garbage or corruption (resynchronised)
  std::uint64_t unknown_id = 0;      ///< whole frames of ids this codec does not know (skipped)
  std::uint64_t signed_refused = 0;  ///< valid frames carrying a signature (not supported)
  std::uint64_t bad_flags = 0;       ///< 0xFD with unknown incompat flags (no MAVLink 2 frame)
  std::uint64_t truncated = 0;       ///< a frame cut short by the end of the input
  std::uint64_t garbage_bytes = 0;   ///< bytes outside any frame
};

/// Reassembles frames from a byte stream (serial) or datagrams (UDP). A bad checksum restarts the
/// search one byte after the false start, so a valid frame hidden behind garbage is still found.
/// A frame of an unknown id cannot be checked (no CRC_EXTRA) and is skipped whole, as autopilots
/// send many messages the bridge does not need.
class Parser {
 public:
  /// Feeds bytes; calls on_frame(const Frame&) for each valid frame, in order.
  template <class OnFrame>
  void feed(const std::uint8_t* data, std::size_t n, OnFrame&& on_frame) {
    feed_frames(buf_, data, n, [this] { return next(); }, [&] { on_frame(frame_); });
  }
  /// The input ended (end of a datagram or file): a partial frame held is counted as truncated
  /// and the bytes after its start are searched again.
  template <class OnFrame>
  void end_of_input(OnFrame&& on_frame) {
    bool counted = false;
    for (;;) {
      while (next()) on_frame(frame_);
      if (buf_.size() == 0) return;
      if (!counted) ++stats_.truncated;
      counted = true;
      buf_.drop(1);
    }
  }
  /// Counters since construction.
  const ParserStats& stats() const noexcept { return stats_; }

 private:
  bool next() noexcept;  ///< extracts one frame into frame_; false when more bytes are needed

  StreamBuffer<kMaxFrame> buf_;  // the same buffer the thruster board's parser stands on
  Frame frame_;
  ParserStats stats_;
};

// ------------------------------------------------------------------------------ sequence tracking

/// How a frame's sequence number relates to its sender's previous ones.
enum class SeqVerdict {
  kFirst,      ///< first frame of this (sysid, compid): accepted
  kInOrder,    ///< previous + 1: accepted
  kGap,        ///< ahead by 2..128: accepted, `lost` frames missing
  kOld,        ///< a repeat or up to 127 behind (a replay), or too far ahead: refused
  kRestart,    ///< kRestartRun consecutive in-order frames that all looked old: the sender restarted
  kUntracked,  ///< more senders than kMaxPeers: accepted unchecked
};

/// The verdict on one frame.
struct SeqResult {
  SeqVerdict verdict;     ///< see SeqVerdict
  std::uint8_t lost = 0;  ///< frames missing before this one (kGap)
  /// True when the frame is to be used.
  bool accepted() const noexcept { return verdict != SeqVerdict::kOld; }
};

/// Totals over all senders.
struct SeqStats {
  std::uint64_t lost = 0;       ///< frames missing in gaps
  std::uint64_t old = 0;        ///< frames refused as repeated or replayed
  std::uint64_t restarts = 0;   ///< senders that restarted their counter
  std::uint64_t untracked = 0;  ///< frames of senders beyond kMaxPeers
};

/// Tracks the sequence number per (sysid, compid). Without MAVLink signing nothing stops a
/// deliberate replay of a long recorded run (it would pass as a restart); this catches repeats,
/// stale frames and a replayed burst shorter than kRestartRun.
class SequenceTracker {
 public:
  static constexpr std::size_t kMaxPeers = 16;   ///< senders tracked (fixed table, no allocation)
  static constexpr int kRestartRun = 8;          ///< in-order "old" frames that prove a restart

  /// Judges one frame's sequence number and records it when accepted.
  SeqResult observe(std::uint8_t sysid, std::uint8_t compid, std::uint8_t seq) noexcept;
  /// Totals since construction.
  const SeqStats& stats() const noexcept { return stats_; }

 private:
  struct Peer {
    std::uint8_t sysid = 0, compid = 0;
    std::uint8_t last = 0;      ///< last accepted sequence number
    std::uint8_t old_last = 0;  ///< last refused one
    int old_run = 0;            ///< consecutive refused frames in order among themselves
  };
  std::array<Peer, kMaxPeers> peers_{};
  std::size_t used_ = 0;
  SeqStats stats_;
};

}  // namespace auv::bridge::mavlink
