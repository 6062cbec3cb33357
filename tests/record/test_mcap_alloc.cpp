// McapWriter::write allocates nothing per message: the chunk buffer and the per-channel message
// indexes are reused across chunks (their own binary: it replaces operator new to count).
#include <catch2/catch.hpp>

#include "../support/allocation_counter.hpp"
#include "auv/record/mcap.hpp"
#include "mcap_test_support.hpp"

namespace rec = auv::record;

TEST_CASE("mcap writer: no allocation per message once the buffers have grown", "[record]") {
  const bool compress = GENERATE(true, false);
  rec::McapWriterOptions options;
  options.compress = compress;
  options.chunk_size = 64 * 1024;
  rec::McapWriter w;
  w.open(rec::test::tmp_path("alloc.mcap"), options);
  const std::uint16_t s = w.add_schema("S", "jsonschema", "{}");
  const std::uint16_t a = w.add_channel(s, "a", "json");
  const std::uint16_t b = w.add_channel(s, "b", "json");
  const std::string payload(300, 'x');
  std::uint32_t i = 0;
  auto write = [&](std::uint32_t n) {
    for (const std::uint32_t end = i + n; i < end; ++i) w.write(i % 3 ? a : b, i, i, i, payload);
  };
  write(2000);  // a few chunks: every buffer at its working size
  const std::uint64_t bytes_before = w.bytes_written();
  const std::size_t probe = g_allocations.load();
  void* volatile p = ::operator new(8);  // a call, not a new-expression: it cannot be elided
  ::operator delete(p);
  if (AUV_COUNT_ALLOCATIONS) REQUIRE(g_allocations.load() == probe + 1);  // the hook sees allocations
  const std::size_t before = g_allocations.load();
  constexpr std::uint32_t kMessages = 20000;
  write(kMessages);
  const std::size_t allocations = g_allocations.load() - before;
  const std::uint64_t chunks = (kMessages * (payload.size() + 31)) / options.chunk_size + 1;
  INFO(allocations << " allocations for " << kMessages << " messages in about " << chunks << " chunks, "
                   << w.bytes_written() - bytes_before << " bytes written");
  // Per chunk: its index entry (and the vectors of the index growing now and then), nothing per message.
  if (AUV_COUNT_ALLOCATIONS) CHECK(allocations <= 4 * chunks);
  CHECK(w.bytes_written() > bytes_before);
  w.close();
}
