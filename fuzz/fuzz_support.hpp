#pragma once
/// What every fuzz target shares: how a broken property is reported (a crash libFuzzer records).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>
#include <vector>

namespace auv::fuzz {

/// Prints why the input broke a property and aborts, so libFuzzer saves it as a crash.
[[noreturn]] inline void fail(const std::string& why) {
  std::fprintf(stderr, "fuzz property broken: %s\n", why.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs body; an exception other than Allowed is a bug (its type and message are reported).
template <class Allowed, class Body>
void only_throws(Body&& body) {
  try {
    body();
  } catch (const Allowed&) {
  } catch (const std::exception& e) {
    fail(std::string("unexpected exception ") + typeid(e).name() + ": " + e.what());
  } catch (...) {
    fail("unexpected exception of a type not derived from std::exception");
  }
}

/// A frame parser's output over one input: the frames it delivered, in order, and its counters.
template <class Frame, class Stats>
struct ParseRun {
  std::vector<Frame> frames;  ///< delivered frames
  Stats stats;                ///< the parser's counters at the end
};

/// Runs a fresh P over size bytes fed in chunks of `chunk`, then finish(parser, keep) (e.g. its
/// end_of_input(keep)); keep(frame) collects each frame.
template <class P, class Frame, class Stats, class Finish>
ParseRun<Frame, Stats> parse_in_chunks(const std::uint8_t* data, std::size_t size, std::size_t chunk, Finish&& finish) {
  ParseRun<Frame, Stats> r;
  P p;
  auto keep = [&](const Frame& f) { r.frames.push_back(f); };
  for (std::size_t i = 0; i < size; i += chunk) p.feed(data + i, std::min(chunk, size - i), keep);
  finish(p, keep);
  r.stats = p.stats();
  return r;
}

/// Writes a 16-bit checksum little-endian at b[at], b[at + 1] (both frame formats send it so).
inline void store_le16(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v & 0xFF);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}

/// What the frame-parser targets share (fuzz_mavlink, fuzz_board). Input byte 0 picks a chunk size
/// (low 7 bits, + 1) and whether repair(bytes) writes the right checksums into the rest first (high
/// bit), so mutated payloads get past the CRC. The rest (size >= 1) is parsed at once and in chunks
/// by parse(data, size, chunk) -> Run {frames, stats}; the two must agree (same(a, b) on the stats
/// and on each frame) and stats.frames must count the frames. Returns the run at once.
template <class Parse, class Repair, class Same>
auto parse_whole_and_chunked(const std::uint8_t* data, std::size_t size, Parse&& parse, Repair&& repair, Same&& same) {
  const std::size_t chunk = std::size_t{data[0] & 0x7Fu} + 1;
  std::vector<std::uint8_t> input(data + 1, data + size);
  if (data[0] & 0x80u) repair(input);
  const auto whole = parse(input.data(), input.size(), input.empty() ? 1 : input.size());
  const auto chunked = parse(input.data(), input.size(), chunk);
  if (!same(whole.stats, chunked.stats)) fail("chunking changed the parser's counters");
  if (whole.frames.size() != chunked.frames.size()) fail("chunking changed the frames delivered");
  if (whole.stats.frames != whole.frames.size()) fail("frame counter differs from frames delivered");
  for (std::size_t i = 0; i < whole.frames.size(); ++i)
    if (!same(whole.frames[i], chunked.frames[i])) fail("chunking changed a frame");
  return whole;
}

}  // namespace auv::fuzz
