#include "auv/bridge/board_protocol.hpp"

#include <algorithm>

namespace auv::bridge::board {

bool Parser::next() noexcept {
  for (;;) {
    if (buf_.size() == 0) return false;
    if (buf_[0] != kStart) {  // skip to the next possible start
      stats_.garbage_bytes += buf_.skip_to(kStart);
      continue;
    }
    if (buf_.size() < 2) return false;
    const std::size_t len = buf_[1];
    if (len > kMaxPayload) {  // no message is this long: not a frame start
      ++stats_.bad_length;
      buf_.drop(1);
      continue;
    }
    const std::size_t total = kHeaderBytes + len + kCrcBytes;
    if (buf_.size() < total) return false;
    const std::uint16_t crc = crc16(buf_.data() + 1, kHeaderBytes - 1 + len);
    const auto sent = static_cast<std::uint16_t>(buf_[kHeaderBytes + len] | buf_[kHeaderBytes + len + 1] << 8);
    if (crc != sent) {
      ++stats_.bad_crc;
      buf_.drop(1);
      continue;
    }
    // A checked frame: one that does not fit the protocol is skipped whole, not searched again.
    const std::optional<std::size_t> expected = type_length(buf_[3]);
    if (!expected) {
      ++stats_.unknown_type;
      buf_.drop(total);
      continue;
    }
    if (*expected != len) {
      ++stats_.bad_length;
      buf_.drop(total);
      continue;
    }
    frame_.seq = buf_[2];
    frame_.type = buf_[3];
    frame_.board_id = buf_[4];
    frame_.len = static_cast<std::uint8_t>(len);
    std::copy(buf_.data() + kHeaderBytes, buf_.data() + kHeaderBytes + len, frame_.payload.data());
    std::fill(frame_.payload.begin() + static_cast<std::ptrdiff_t>(len), frame_.payload.end(), std::uint8_t{0});
    ++stats_.frames;
    buf_.drop(total);
    return true;
  }
}

SeqResult SequenceCheck::observe(std::uint8_t seq, std::optional<std::uint8_t> newest) noexcept {
  // Ahead of the newest number that may arrive (an answer to a set-point never sent): refused.
  if (newest) {
    const auto beyond = static_cast<std::uint8_t>(seq - *newest);
    if (beyond >= 1 && beyond <= 128) {
      ++stats_.old;
      return {SeqVerdict::kOld};
    }
  }
  if (!have_) {
    have_ = true;
    last_ = seq;
    return {SeqVerdict::kFirst};
  }
  const auto ahead = static_cast<std::uint8_t>(seq - last_);  // modulo 256
  if (ahead == 0 || ahead > 128) {  // a repeat or a number from the last 127
    ++stats_.old;
    return {SeqVerdict::kOld};
  }
  last_ = seq;
  if (ahead == 1) return {SeqVerdict::kInOrder};
  const auto lost = static_cast<std::uint8_t>(ahead - 1);
  stats_.lost += lost;
  return {SeqVerdict::kGap, lost};
}

}  // namespace auv::bridge::board
