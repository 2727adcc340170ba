// monitor/include/exo/monitor/mcap_writer.hpp: an MCAP file writer (https://mcap.dev/spec, version
// 0): the log format Foxglove, PlotJuggler and the mcap tools read. Messages are stored as they
// come (for exohil: their CDR bytes, with the IDL text as an omgidl schema), in uncompressed
// chunks, each followed by its message indexes; close() writes the summary section (schemas,
// channels, statistics, chunk indexes, summary offsets) and the footer. Schemas and channels are
// written outside the chunks as they are added, and a chunk is written whole once it is full, so
// a process that dies leaves a file readable up to its last finished chunk.
#pragma once
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace exo::monitor {

/// CRC-32 (ISO-HDLC, as zlib), the checksum MCAP uses.
[[nodiscard]] std::uint32_t crc32(const std::uint8_t* data, std::size_t n,
                                  std::uint32_t crc = 0) noexcept;

class McapWriter {
 public:
  /// Creates (truncates) the file and writes the magic and the header; std::runtime_error naming
  /// the file when it cannot.
  explicit McapWriter(const std::string& path, const std::string& profile = "",
                      std::size_t chunk_bytes = 1 << 20);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// A schema (e.g. name "exo::msg::SimTruth", encoding "omgidl", data the IDL text); its id.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  /// A channel (topic, message encoding e.g. "cdr") of a schema; its id.
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// One message; times in ns (log time: when it was received).
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  /// Writes the open chunk, the summary and the footer; closes the file. Called by the destructor.
  void close();

  [[nodiscard]] std::uint64_t messages() const noexcept { return message_count_; }
  [[nodiscard]] std::uint32_t chunks() const noexcept {
    return static_cast<std::uint32_t>(chunk_index_.size());
  }

 private:
  struct ChunkIndex {
    std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0;
    std::uint64_t size = 0;
  };
  void flush_chunk();
  void put(const std::vector<std::uint8_t>& bytes);

  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t chunk_bytes_;
  std::uint64_t offset_ = 0;         // bytes written to the file
  std::vector<std::uint8_t> chunk_;  // the records of the open chunk
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_messages_;
  std::vector<std::vector<std::uint8_t>> schemas_, channels_;  // their records, for the summary
  std::vector<ChunkIndex> chunk_index_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_time_ = 0, end_time_ = 0;
  bool closed_ = false;
};

}  // namespace exo::monitor
