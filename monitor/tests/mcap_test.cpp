// monitor/tests/mcap_test.cpp: the MCAP writer's file, walked record by record: magic at both
// ends, every chunk's CRC, every message inside a chunk, indexes pointing at their records, the
// summary found from the footer; and a file cut short keeps its finished chunks.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "exo/monitor/mcap_writer.hpp"

namespace exo::monitor {
namespace {

std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
template <class T>
T num(const std::vector<std::uint8_t>& b, std::size_t at) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    v |= static_cast<T>(static_cast<T>(b.at(at + i)) << (8 * i));
  return v;
}

struct Walk {
  int schemas = 0, channels = 0, chunks = 0, messages = 0, indexes = 0, bad_crc = 0;
  bool data_end = false, footer = false;
  std::uint64_t summary_start = 0;
};

// Walks the records from after the magic; stops at the first that does not fit (a cut file).
Walk walk(const std::vector<std::uint8_t>& b) {
  Walk w;
  std::size_t at = 8;
  while (at + 9 <= b.size()) {
    const std::uint8_t op = b[at];
    const auto len = num<std::uint64_t>(b, at + 1);
    if (at + 9 + len > b.size()) break;
    const std::size_t c = at + 9;
    if (op == 0x03) ++w.schemas;
    if (op == 0x04) ++w.channels;
    if (op == 0x07) ++w.indexes;
    if (op == 0x0F) w.data_end = true;
    if (op == 0x02) {
      w.footer = true;
      w.summary_start = num<std::uint64_t>(b, c);
    }
    if (op == 0x06) {
      ++w.chunks;
      const auto size = num<std::uint64_t>(b, c + 16);
      const auto crc = num<std::uint32_t>(b, c + 24);
      const auto clen = num<std::uint32_t>(b, c + 28);
      const std::size_t rec = c + 32 + clen + 8;
      if (crc32(b.data() + rec, size) != crc) ++w.bad_crc;
      for (std::size_t r = rec; r < rec + size;) {
        if (b[r] == 0x05) ++w.messages;
        r += 9 + num<std::uint64_t>(b, r + 1);
      }
    }
    at = c + len;
    if (op == 0x02) break;
  }
  return w;
}

TEST(Mcap, Crc32IsZlibs) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(Mcap, ChunkedFileWithSummary) {
  const std::string path = ::testing::TempDir() + "/exo_mcap_test.mcap";
  {
    McapWriter w(path, "", 4096);
    const auto s =
        w.add_schema("exo::msg::Sample", "omgidl", "module exo { struct Sample { double x; }; };");
    const auto a = w.add_channel(s, "sim/truth", "cdr");
    const auto b = w.add_channel(s, "exo/status", "cdr", {{"rate_hz", "1000"}});
    for (std::uint32_t k = 0; k < 3000; ++k) {
      const std::array<std::uint8_t, 12> payload{0, 1, 0, 0, static_cast<std::uint8_t>(k), 0, 0, 0,
                                                 0, 0, 0, 0};
      w.write(k % 3 == 0 ? b : a, k, 1000000ull * k, 1000000ull * k, payload.data(),
              payload.size());
    }
    EXPECT_EQ(w.messages(), 3000u);
    EXPECT_GT(w.chunks(), 10u);
  }
  const std::vector<std::uint8_t> bytes = read_all(path);
  ASSERT_GT(bytes.size(), 16u);
  const std::array<std::uint8_t, 8> magic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  EXPECT_EQ(std::memcmp(bytes.data(), magic.data(), 8), 0);
  EXPECT_EQ(std::memcmp(bytes.data() + bytes.size() - 8, magic.data(), 8), 0);
  const Walk w = walk(bytes);
  EXPECT_EQ(w.messages, 3000);
  EXPECT_EQ(w.bad_crc, 0);
  EXPECT_TRUE(w.data_end);
  ASSERT_TRUE(w.footer);
  EXPECT_EQ(bytes.at(w.summary_start), 0x03);  // the summary starts with the schemas
  EXPECT_EQ(w.schemas, 2);                     // once in the data, once in the summary
  EXPECT_EQ(w.channels, 4);
  EXPECT_EQ(w.indexes, 2 * w.chunks);  // one message index per channel and chunk
}

TEST(Mcap, AFileCutShortKeepsItsFinishedChunks) {
  const std::string path = ::testing::TempDir() + "/exo_mcap_cut.mcap";
  {
    McapWriter w(path, "", 2048);
    const auto s = w.add_schema("S", "omgidl", "struct S { long x; };");
    const auto c = w.add_channel(s, "t", "cdr");
    const std::array<std::uint8_t, 8> payload{0, 1, 0, 0, 7, 0, 0, 0};
    for (std::uint32_t k = 0; k < 1000; ++k) w.write(c, k, k, k, payload.data(), payload.size());
  }
  std::vector<std::uint8_t> bytes = read_all(path);
  const Walk whole = walk(bytes);
  // cut in the middle of the data: what was finished before the cut is all there
  bytes.resize(bytes.size() / 2);
  const Walk cut = walk(bytes);
  EXPECT_FALSE(cut.footer);
  EXPECT_GT(cut.chunks, 0);
  EXPECT_LT(cut.chunks, whole.chunks);
  EXPECT_EQ(cut.bad_crc, 0);
  EXPECT_GT(cut.messages, 300);
}

TEST(Mcap, BadUseIsNamed) {
  EXPECT_THROW(McapWriter("/nonexistent/dir/x.mcap"), std::runtime_error);
  const std::string path = ::testing::TempDir() + "/exo_mcap_bad.mcap";
  McapWriter w(path);
  const std::uint8_t x = 0;
  EXPECT_THROW(w.write(3, 0, 0, 0, &x, 1), std::runtime_error);
}

}  // namespace
}  // namespace exo::monitor
