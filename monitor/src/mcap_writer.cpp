// monitor/src/mcap_writer.cpp: the records of the MCAP spec: opcode (1 byte), length (8),
// content; little-endian; strings and byte arrays with a u32 length prefix (records inside a chunk
// with u64), maps with a u32 byte length.
#include "exo/monitor/mcap_writer.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace exo::monitor {

namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F
};

struct Bytes {
  std::vector<std::uint8_t> b;
  template <class T>
  void num(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void str(const std::string& s) {
    num(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void raw(const std::vector<std::uint8_t>& v) { b.insert(b.end(), v.begin(), v.end()); }
};

std::vector<std::uint8_t> record(Op op, const Bytes& content) {
  Bytes r;
  r.num(static_cast<std::uint8_t>(op));
  r.num(static_cast<std::uint64_t>(content.b.size()));
  r.raw(content.b);
  return r.b;
}

std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc) noexcept {
  static const std::array<std::uint32_t, 256> table = make_table();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

McapWriter::McapWriter(const std::string& path, const std::string& profile, std::size_t chunk_bytes)
    : path_(path), chunk_bytes_(chunk_bytes) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  put({kMagic.begin(), kMagic.end()});
  Bytes h;
  h.str(profile);
  h.str("exohil");
  put(record(kHeader, h));
  std::fflush(file_);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

void McapWriter::put(const std::vector<std::uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
  offset_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  Bytes s;
  s.num(id);
  s.str(name);
  s.str(encoding);
  s.str(data);
  schemas_.push_back(record(kSchema, s));
  put(schemas_.back());
  std::fflush(file_);
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  Bytes c;
  c.num(id);
  c.num(schema_id);
  c.str(topic);
  c.str(message_encoding);
  Bytes m;
  for (const auto& [k, v] : metadata) {
    m.str(k);
    m.str(v);
  }
  c.num(static_cast<std::uint32_t>(m.b.size()));
  c.raw(m.b);
  channels_.push_back(record(kChannel, c));
  put(channels_.back());
  std::fflush(file_);
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::write(std::uint16_t channel, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (closed_) throw std::runtime_error(path_ + ": write after close");
  if (channel >= channels_.size())
    throw std::runtime_error(path_ + ": message on channel " + std::to_string(channel) +
                             ", which was never added");
  Bytes m;
  m.num(channel);
  m.num(sequence);
  m.num(log_time);
  m.num(publish_time);
  m.b.insert(m.b.end(), data, data + size);
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time;
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_messages_[channel].emplace_back(log_time, chunk_.size());
  const std::vector<std::uint8_t> r = record(kMessage, m);
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  if (message_count_ == 0) start_time_ = end_time_ = log_time;
  start_time_ = std::min(start_time_, log_time);
  end_time_ = std::max(end_time_, log_time);
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= chunk_bytes_) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci;
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.offset = offset_;
  ci.size = chunk_.size();
  Bytes c;
  c.num(chunk_start_);
  c.num(chunk_end_);
  c.num(static_cast<std::uint64_t>(chunk_.size()));
  c.num(crc32(chunk_.data(), chunk_.size()));
  c.str("");  // no compression
  c.num(static_cast<std::uint64_t>(chunk_.size()));
  c.raw(chunk_);
  const std::vector<std::uint8_t> r = record(kChunk, c);
  ci.length = r.size();
  put(r);
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_messages_) {
    Bytes mi;
    mi.num(channel);
    mi.num(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      mi.num(t);
      mi.num(off);
    }
    ci.index_offsets[channel] = offset_;
    put(record(kMessageIndex, mi));
  }
  ci.index_length = offset_ - index_start;
  chunk_index_.push_back(ci);
  chunk_.clear();
  chunk_messages_.clear();
  std::fflush(file_);
}

void McapWriter::close() {
  if (closed_ || !file_) return;
  closed_ = true;
  flush_chunk();
  Bytes de;
  de.num(static_cast<std::uint32_t>(0));  // no data section CRC (each chunk has its own)
  put(record(kDataEnd, de));
  // summary: one group per record kind, each listed in a summary offset
  const std::uint64_t summary_start = offset_;
  std::vector<std::array<std::uint64_t, 3>> groups;  // opcode, start, length
  const auto group = [&](Op op, const std::vector<std::vector<std::uint8_t>>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : records) put(r);
    groups.push_back({op, start, offset_ - start});
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  Bytes st;
  st.num(message_count_);
  st.num(static_cast<std::uint16_t>(schemas_.size()));
  st.num(static_cast<std::uint32_t>(channels_.size()));
  st.num(static_cast<std::uint32_t>(0));  // attachments
  st.num(static_cast<std::uint32_t>(0));  // metadata
  st.num(static_cast<std::uint32_t>(chunk_index_.size()));
  st.num(start_time_);
  st.num(end_time_);
  Bytes counts;
  for (const auto& [ch, n] : channel_counts_) {
    counts.num(ch);
    counts.num(n);
  }
  st.num(static_cast<std::uint32_t>(counts.b.size()));
  st.raw(counts.b);
  group(kStatistics, {record(kStatistics, st)});
  std::vector<std::vector<std::uint8_t>> cis;
  for (const ChunkIndex& ci : chunk_index_) {
    Bytes b;
    b.num(ci.start_time);
    b.num(ci.end_time);
    b.num(ci.offset);
    b.num(ci.length);
    Bytes offs;
    for (const auto& [ch, off] : ci.index_offsets) {
      offs.num(ch);
      offs.num(off);
    }
    b.num(static_cast<std::uint32_t>(offs.b.size()));
    b.raw(offs.b);
    b.num(ci.index_length);
    b.str("");
    b.num(ci.size);  // compressed size (uncompressed: the same)
    b.num(ci.size);
    cis.push_back(record(kChunkIndex, b));
  }
  group(kChunkIndex, cis);
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    Bytes so;
    so.num(static_cast<std::uint8_t>(g[0]));
    so.num(g[1]);
    so.num(g[2]);
    put(record(kSummaryOffset, so));
  }
  Bytes f;
  f.num(summary_start);
  f.num(summary_offset_start);
  f.num(static_cast<std::uint32_t>(0));  // no summary CRC
  put(record(kFooter, f));
  put({kMagic.begin(), kMagic.end()});
  std::fclose(file_);
  file_ = nullptr;
}

}  // namespace exo::monitor
