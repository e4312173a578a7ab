// The one FNV-1a (core/hash.hpp) against the published FNV-1a 64 test vectors, and the seed
// stream labels (core/seed_streams.hpp): all distinct, so no two purposes share a stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "swarmform/core/hash.hpp"
#include "swarmform/core/seed_streams.hpp"

namespace swarmform {
namespace {

TEST(Fnv1a, PublishedTestVectors) {
  // draft-eastlake-fnv, FNV-1a 64: "", "a", "foobar".
  EXPECT_EQ(fnv1a(""), 0xCBF29CE484222325ull);
  EXPECT_EQ(fnv1a("a"), 0xAF63DC4C8601EC8Cull);
  EXPECT_EQ(fnv1a("foobar"), 0x85944171F73967E8ull);
  static_assert(fnv1a("a") == 0xAF63DC4C8601EC8Cull, "usable in constant expressions");
}

TEST(Fnv1a, BytesStepsAndContinuationAgree) {
  const std::string text = "level-5-crowd";
  EXPECT_EQ(fnv1a_bytes(text.data(), text.size()), fnv1a(text));
  EXPECT_EQ(fnv1a("crowd", fnv1a("level-5-")), fnv1a(text));
  std::uint64_t h = kFnv1aOffset;
  for (const char c : text) h = fnv1a_step(h, static_cast<unsigned char>(c));
  EXPECT_EQ(h, fnv1a(text));
  // A byte above 0x7f is hashed as its unsigned value (a signed char would flip the high bits).
  const std::string high = "\xC3\xA9";
  EXPECT_EQ(fnv1a(high), fnv1a_step(fnv1a_step(kFnv1aOffset, 0xC3), 0xA9));
}

TEST(SeedStreams, EveryLabelIsDistinct) {
  using namespace seed_stream;
  std::vector<std::uint64_t> labels{
      kSimulation, kSchedulePhase, kDropout, kDropoutSub,    kFaultDraw,    kFaultDrawSub,
      kDiscStart,  kRobotCount,    kLayout,  kFixedHeadings, kLocalRunDisc, kLocalRunSimulation,
      kPolicy};
  std::sort(labels.begin(), labels.end());
  EXPECT_EQ(std::adjacent_find(labels.begin(), labels.end()), labels.end());
}

}  // namespace
}  // namespace swarmform
