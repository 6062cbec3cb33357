#include "auv/bridge/mavlink.hpp"

#include <algorithm>
#include <utility>

namespace auv::bridge::mavlink {
namespace {

/// The MessageInfo of each alternative of Message, in one table built at compile time.
template <std::size_t... I>
constexpr std::array<MessageInfo, sizeof...(I)> info_table(std::index_sequence<I...>) {
  return {MessageInfo{std::variant_alternative_t<I, Message>::kId, crc_extra<std::variant_alternative_t<I, Message>>(),
                      max_length<std::variant_alternative_t<I, Message>>(),
                      std::variant_alternative_t<I, Message>::kName}...};
}
constexpr auto kInfo = info_table(std::make_index_sequence<std::variant_size_v<Message>>{});

/// Decodes the frame as alternative I of Message when its id matches, else tries the next one.
template <std::size_t I = 0>
std::optional<Message> decode_any(const Frame& frame) noexcept {
  if constexpr (I == std::variant_size_v<Message>) {
    return std::nullopt;
  } else {
    using M = std::variant_alternative_t<I, Message>;
    if (const std::optional<M> m = decode<M>(frame)) return Message{*m};
    return decode_any<I + 1>(frame);
  }
}

}  // namespace

std::optional<MessageInfo> message_info(std::uint32_t msgid) noexcept {
  for (const MessageInfo& i : kInfo)
    if (i.id == msgid) return i;
  return std::nullopt;
}

std::optional<Message> decode(const Frame& frame) noexcept { return decode_any(frame); }

namespace detail {

EncodedFrame finish_frame(const Header& header, std::uint8_t extra, const std::uint8_t* payload,
                          std::size_t full) noexcept {
  // MAVLink 2 drops the payload's trailing zero bytes; the first byte always stays.
  std::size_t len = full;
  while (len > 1 && payload[len - 1] == 0) --len;
  EncodedFrame f;
  std::uint8_t* b = f.bytes.data();
  b[0] = kStx;
  b[1] = static_cast<std::uint8_t>(len);
  b[2] = 0;  // incompat: unsigned
  b[3] = 0;  // compat
  b[4] = header.seq;
  b[5] = header.sysid;
  b[6] = header.compid;
  b[7] = static_cast<std::uint8_t>(header.msgid & 0xFF);
  b[8] = static_cast<std::uint8_t>((header.msgid >> 8) & 0xFF);
  b[9] = static_cast<std::uint8_t>((header.msgid >> 16) & 0xFF);
  std::copy(payload, payload + len, b + kHeaderBytes);
  // The checksum covers everything after STX, then the message's CRC_EXTRA.
  const std::uint16_t crc = crc_accumulate(extra, crc16(b + 1, kHeaderBytes - 1 + len));
  b[kHeaderBytes + len] = static_cast<std::uint8_t>(crc & 0xFF);
  b[kHeaderBytes + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  f.size = kHeaderBytes + len + kChecksumBytes;
  return f;
}

}  // namespace detail

bool Parser::next() noexcept {
  for (;;) {
    if (buf_.size() == 0) return false;
    if (buf_[0] != kStx) {  // skip to the next possible start
      stats_.garbage_bytes += buf_.skip_to(kStx);
      continue;
    }
    if (buf_.size() < kHeaderBytes) return false;
    const std::uint8_t len = buf_[1];
    const std::uint8_t incompat = buf_[2];
    if ((incompat & ~kIncompatSigned) != 0) {  // no MAVLink 2 frame has these: a false start
      ++stats_.bad_flags;
      buf_.drop(1);
      continue;
    }
    const bool is_signed = (incompat & kIncompatSigned) != 0;
    const std::size_t total = kHeaderBytes + len + kChecksumBytes + (is_signed ? kSignatureBytes : 0);
    if (buf_.size() < total) return false;
    const std::uint32_t msgid = static_cast<std::uint32_t>(buf_[7]) | static_cast<std::uint32_t>(buf_[8]) << 8 |
                                static_cast<std::uint32_t>(buf_[9]) << 16;
    const std::optional<MessageInfo> info = message_info(msgid);
    if (!info) {
      ++stats_.unknown_id;
      buf_.drop(total);
      continue;
    }
    const std::uint16_t crc = crc_accumulate(info->crc_extra, crc16(buf_.data() + 1, kHeaderBytes - 1 + len));
    const std::uint16_t sent = static_cast<std::uint16_t>(buf_[kHeaderBytes + len] | buf_[kHeaderBytes + len + 1] << 8);
    if (crc != sent) {
      ++stats_.bad_crc;
      buf_.drop(1);
      continue;
    }
    if (is_signed) {  // a whole, valid frame whose signature this codec cannot check
      ++stats_.signed_refused;
      buf_.drop(total);
      continue;
    }
    frame_.header = Header{buf_[4], buf_[5], buf_[6], incompat, buf_[3], msgid};
    frame_.len = len;
    std::copy(buf_.data() + kHeaderBytes, buf_.data() + kHeaderBytes + len, frame_.payload.data());
    std::fill(frame_.payload.begin() + len, frame_.payload.end(), std::uint8_t{0});
    ++stats_.frames;
    buf_.drop(total);
    return true;
  }
}

SeqResult SequenceTracker::observe(std::uint8_t sysid, std::uint8_t compid, std::uint8_t seq) noexcept {
  Peer* p = nullptr;
  for (std::size_t i = 0; i < used_; ++i)
    if (peers_[i].sysid == sysid && peers_[i].compid == compid) p = &peers_[i];
  if (!p) {
    if (used_ == peers_.size()) {
      ++stats_.untracked;
      return {SeqVerdict::kUntracked};
    }
    p = &peers_[used_++];
    *p = Peer{sysid, compid, seq, 0, 0};
    return {SeqVerdict::kFirst};
  }
  const auto ahead = static_cast<std::uint8_t>(seq - p->last);  // modulo 256
  if (ahead >= 1 && ahead <= 128) {
    p->last = seq;
    p->old_run = 0;
    if (ahead == 1) return {SeqVerdict::kInOrder};
    const auto lost = static_cast<std::uint8_t>(ahead - 1);
    stats_.lost += lost;
    return {SeqVerdict::kGap, lost};
  }
  // A repeat, a number from the last 127, or a jump too far ahead to tell from one.
  p->old_run = (p->old_run > 0 && seq == static_cast<std::uint8_t>(p->old_last + 1)) ? p->old_run + 1 : 1;
  p->old_last = seq;
  if (p->old_run >= kRestartRun) {
    p->last = seq;
    p->old_run = 0;
    ++stats_.restarts;
    return {SeqVerdict::kRestart};
  }
  ++stats_.old;
  return {SeqVerdict::kOld};
}

}  // namespace auv::bridge::mavlink
