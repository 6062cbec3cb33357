#pragma once
/// The byte buffer under a streaming frame parser (the thruster board's and MAVLink's):
/// bytes are absorbed up to a fixed capacity, frames (or false starts) dropped from the front, and
/// bytes before the next start marker skipped. feed_frames() is the loop every such parser runs.
/// No allocation, no exceptions.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace auv::bridge {

/// A fixed buffer of N bytes, filled at the back and consumed at the front.
template <std::size_t N>
class StreamBuffer {
 public:
  /// Copies as many of the n bytes as fit; returns how many.
  std::size_t absorb(const std::uint8_t* data, std::size_t n) noexcept {
    const std::size_t took = std::min(n, N - fill_);
    std::copy(data, data + took, buf_.data() + fill_);
    fill_ += took;
    return took;
  }
  /// Drops the first n bytes (n <= size()).
  void drop(std::size_t n) noexcept {
    std::copy(buf_.data() + n, buf_.data() + fill_, buf_.data());
    fill_ -= n;
  }
  /// Drops the bytes before the first `start` (all when there is none); returns how many.
  std::size_t skip_to(std::uint8_t start) noexcept {
    std::uint8_t* end = buf_.data() + fill_;
    const auto skip = static_cast<std::size_t>(std::find(buf_.data(), end, start) - buf_.data());
    drop(skip);
    return skip;
  }
  /// Forgets every byte held.
  void clear() noexcept { fill_ = 0; }
  std::size_t size() const noexcept { return fill_; }           ///< bytes held
  const std::uint8_t* data() const noexcept { return buf_.data(); }  ///< the first byte held
  std::uint8_t operator[](std::size_t i) const noexcept { return buf_[i]; }

 private:
  std::array<std::uint8_t, N> buf_{};
  std::size_t fill_ = 0;
};

/// Feeds n bytes through buf: next() extracts one frame from the buffer (true) or needs more
/// bytes (false); on_frame() gets each frame next() extracted, in order.
template <std::size_t N, class Next, class OnFrame>
void feed_frames(StreamBuffer<N>& buf, const std::uint8_t* data, std::size_t n, Next&& next, OnFrame&& on_frame) {
  for (;;) {
    while (next()) on_frame();
    if (n == 0) return;
    const std::size_t took = buf.absorb(data, n);
    data += took;
    n -= took;
  }
}

}  // namespace auv::bridge
