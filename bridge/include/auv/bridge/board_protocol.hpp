#pragma once
/// The plain framed serial protocol of a thruster board (docs/thruster-board-protocol.md): the host
/// sends a SETPOINT (eight pulse widths) at the control rate, the board answers each with a
/// TELEMETRY (alive flags, RPM, current, fault codes) echoing the set-point's sequence number.
/// No allocation, no exceptions and no I/O in encode, decode or parse.
///
/// Frame, byte by byte: 0xA5, len (payload bytes), seq, type, board id, payload…, CRC-16 (little-
/// endian) over the bytes from len to the payload's end. The CRC is CRC-16/CCITT-FALSE (poly 0x1021,
/// init 0xFFFF, not reflected, no final xor; check value 0x29B1 over "123456789").
///
/// Each message lists its fields ONCE, in wire order, in visit(): encoding, decoding and the payload
/// length are derived from that list. Every multi-byte value is little-endian.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "auv/bridge/mavlink.hpp"
#include "auv/bridge/stream_buffer.hpp"

namespace auv::bridge::board {

inline constexpr std::uint8_t kStart = 0xA5;        ///< start-of-frame marker
inline constexpr std::size_t kHeaderBytes = 5;      ///< start, len, seq, type, board id
inline constexpr std::size_t kCrcBytes = 2;         ///< CRC-16/CCITT-FALSE, little-endian
inline constexpr std::uint16_t kCrcInit = 0xFFFF;   ///< CRC-16/CCITT-FALSE initial value
inline constexpr std::size_t kChannels = 8;         ///< thrusters a board drives

/// One byte into CRC-16/CCITT-FALSE (poly 0x1021, MSB first, no reflection).
constexpr std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) noexcept {
  crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(byte) << 8));
  for (int i = 0; i < 8; ++i)
    crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  return crc;
}

/// CRC-16/CCITT-FALSE of n bytes, continuing from crc.
constexpr std::uint16_t crc16(const std::uint8_t* data, std::size_t n, std::uint16_t crc = kCrcInit) noexcept {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

// ------------------------------------------------------------------------------------- messages

/// SETPOINT flag bits.
inline constexpr std::uint8_t kFlagArmed = 0x01;  ///< outputs follow the widths; clear: the board holds every output at neutral

/// SETPOINT (host → board, type 0x01): one pulse width per output, sent at the control rate.
struct Setpoint {
  static constexpr std::uint8_t kType = 0x01;
  static constexpr const char* kName = "SETPOINT";
  std::array<std::uint16_t, kChannels> pulse_us{};  ///< output i + 1's pulse width (µs)
  std::uint8_t flags = 0;                           ///< kFlagArmed; other bits 0 (reserved)
  template <class V, class M>
  static constexpr void visit(V& v, M& m) {
    v.field("pulse_us", m.pulse_us);
    v.field("flags", m.flags);
  }
};

/// TELEMETRY status bits.
inline constexpr std::uint8_t kStatusArmed = 0x01;     ///< the outputs follow the set-point (it was armed)
inline constexpr std::uint8_t kStatusWatchdog = 0x02;  ///< the board zeroed its outputs (no set-point in time) since the last reply

/// Fault codes of TELEMETRY (per thruster; 0: none). The board sets its alive bit clear with any
/// code but kFaultWidthRefused.
enum FaultCode : std::uint8_t {
  kFaultNone = 0,          ///< working
  kFaultNoEsc = 1,         ///< the ESC/driver does not answer
  kFaultOvercurrent = 2,   ///< current above the board's limit: output cut
  kFaultOvertemp = 3,      ///< driver too hot: output cut
  kFaultStalled = 4,       ///< commanded but not turning (fouled propeller)
  kFaultUndervoltage = 5,  ///< supply too low
  kFaultWidthRefused = 6,  ///< the width was outside the board's limits: neutral held
};

/// TELEMETRY (board → host, type 0x81): the answer to one SETPOINT, with its seq.
struct Telemetry {
  static constexpr std::uint8_t kType = 0x81;
  static constexpr const char* kName = "TELEMETRY";
  std::uint8_t alive_mask = 0;                         ///< bit i: thruster i + 1's ESC answers
  std::uint8_t status = 0;                             ///< kStatusArmed, kStatusWatchdog
  std::array<std::int16_t, kChannels> rpm{};           ///< measured shaft speed (rev/min, signed)
  std::array<std::uint16_t, kChannels> current_ca{};   ///< measured motor current (0.01 A)
  std::array<std::uint8_t, kChannels> fault{};         ///< FaultCode per thruster
  template <class V, class M>
  static constexpr void visit(V& v, M& m) {
    v.field("alive_mask", m.alive_mask);
    v.field("status", m.status);
    v.field("rpm", m.rpm);
    v.field("current_ca", m.current_ca);
    v.field("fault", m.fault);
  }
};

// ------------------------------------------------------------------------------ derived from visit

namespace detail {

/// Walks a field list adding up the payload bytes.
struct Length {
  std::size_t bytes = 0;
  template <class T>
  constexpr void field(const char*, const T&) {
    using E = mavlink::detail::Element<T>;
    bytes += sizeof(typename E::Type) * (E::kCount ? E::kCount : 1);
  }
};

/// Fields are written and read little-endian by the same visitors as MAVLink's payloads (numbers
/// and arrays of numbers, element by element).
using Writer = mavlink::detail::Writer;
using Reader = mavlink::detail::Reader;

}  // namespace detail

/// Payload bytes of message M (from its field list).
template <class M>
constexpr std::size_t payload_length() {
  detail::Length l;
  M m{};
  M::visit(l, m);
  return l.bytes;
}

/// The largest payload of any message: longer `len` bytes are refused at once (a false start).
inline constexpr std::size_t kMaxPayload =
    payload_length<Setpoint>() > payload_length<Telemetry>() ? payload_length<Setpoint>() : payload_length<Telemetry>();
inline constexpr std::size_t kMaxFrame = kHeaderBytes + kMaxPayload + kCrcBytes;  ///< bytes of the longest frame

/// The payload length of a message type; empty for a type this protocol does not define.
constexpr std::optional<std::size_t> type_length(std::uint8_t type) noexcept {
  if (type == Setpoint::kType) return payload_length<Setpoint>();
  if (type == Telemetry::kType) return payload_length<Telemetry>();
  return std::nullopt;
}

/// A frame as received (CRC good, known type, right length).
struct Frame {
  std::uint8_t seq = 0;                             ///< sequence number
  std::uint8_t type = 0;                            ///< message type
  std::uint8_t board_id = 0;                        ///< the board it is for / from
  std::uint8_t len = 0;                             ///< payload bytes
  std::array<std::uint8_t, kMaxPayload> payload{};  ///< first len valid
};

/// The bytes of one encoded frame (no allocation).
struct EncodedFrame {
  std::array<std::uint8_t, kMaxFrame> bytes{};  ///< frame bytes, first `size` valid
  std::size_t size = 0;                         ///< frame length in bytes
  const std::uint8_t* data() const noexcept { return bytes.data(); }
};

/// The frame carrying msg, for/from board_id, with sequence number seq.
template <class M>
EncodedFrame encode(const M& msg, std::uint8_t board_id, std::uint8_t seq) noexcept {
  constexpr std::size_t len = payload_length<M>();
  EncodedFrame f;
  std::uint8_t* b = f.bytes.data();
  b[0] = kStart;
  b[1] = static_cast<std::uint8_t>(len);
  b[2] = seq;
  b[3] = M::kType;
  b[4] = board_id;
  detail::Writer w{b + kHeaderBytes};
  M::visit(w, msg);
  const std::uint16_t crc = crc16(b + 1, kHeaderBytes - 1 + len);
  b[kHeaderBytes + len] = static_cast<std::uint8_t>(crc & 0xFF);
  b[kHeaderBytes + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  f.size = kHeaderBytes + len + kCrcBytes;
  return f;
}

/// The message a frame carries when it is an M of the right length; empty otherwise.
template <class M>
std::optional<M> decode(const Frame& frame) noexcept {
  if (frame.type != M::kType || frame.len != payload_length<M>()) return std::nullopt;
  M m{};
  detail::Reader r{frame.payload.data()};
  M::visit(r, m);
  return m;
}

// ------------------------------------------------------------------------------ streaming parser

/// What the parser has seen (every refused frame counted once).
struct ParserStats {
  std::uint64_t frames = 0;         ///< frames delivered (CRC good, known type, right length)
  std::uint64_t bad_crc = 0;        ///< checksum wrong: corruption or a false start (resynchronised)
  std::uint64_t bad_length = 0;     ///< len beyond any message (a false start), or not its type's length
  std::uint64_t unknown_type = 0;   ///< whole, checked frames of a type this protocol does not define
  std::uint64_t garbage_bytes = 0;  ///< bytes outside any frame
};

/// Reassembles frames from a byte stream. A bad checksum or an impossible length restarts the
/// search one byte after the false start, so a valid frame behind garbage is still found; a frame
/// whose CRC is good but whose type or length is wrong is skipped whole.
class Parser {
 public:
  /// Feeds bytes; calls on_frame(const Frame&) for each valid frame, in order.
  template <class OnFrame>
  void feed(const std::uint8_t* data, std::size_t n, OnFrame&& on_frame) {
    feed_frames(buf_, data, n, [this] { return next(); }, [&] { on_frame(frame_); });
  }
  /// Forgets a partial frame (the link went down: what follows is another stream); counters stay.
  void reset() noexcept { buf_.clear(); }
  /// Bytes held of a frame not yet complete.
  std::size_t pending() const noexcept { return buf_.size(); }
  /// Counters since construction.
  const ParserStats& stats() const noexcept { return stats_; }

 private:
  bool next() noexcept;  ///< extracts one frame into frame_; false when more bytes are needed

  StreamBuffer<kMaxFrame> buf_;
  Frame frame_;
  ParserStats stats_;
};

// ------------------------------------------------------------------------------ sequence check

/// The verdicts and totals are MAVLink's (auv/bridge/mavlink.hpp), one vocabulary for both
/// protocols; this check gives kFirst, kInOrder, kGap (with `lost`) or kOld (a repeat, up to 127
/// behind, or beyond what may be answered), never kRestart or kUntracked.
using SeqVerdict = mavlink::SeqVerdict;
using SeqResult = mavlink::SeqResult;
using SeqStats = mavlink::SeqStats;  ///< lost and old counted; restarts and untracked stay 0

/// Checks one direction's sequence numbers (modulo 256). A reply echoes the set-point it answers,
/// so the host also gives the newest seq it has sent: a reply ahead of that answers nothing sent
/// and is refused.
class SequenceCheck {
 public:
  /// Judges seq and records it when accepted. `newest` (when given) is the newest number that
  /// may arrive; anything ahead of it (by 1..128) is refused.
  SeqResult observe(std::uint8_t seq, std::optional<std::uint8_t> newest = std::nullopt) noexcept;
  /// Forgets the last number (a new peer or stream): the next one is kFirst. Totals stay.
  void reset() noexcept { have_ = false; }
  /// Totals since construction.
  const SeqStats& stats() const noexcept { return stats_; }

 private:
  bool have_ = false;
  std::uint8_t last_ = 0;
  SeqStats stats_;
};

}  // namespace auv::bridge::board
