#pragma once
// An MCAP file (https://mcap.dev/spec, version 0) written by hand: magic, Header, the schemas
// and channels, the messages in uncompressed chunks of about 1 MiB with their message indexes,
// DataEnd, and a summary (schemas, channels, Statistics, chunk indexes, summary offsets) so that
// a reader can seek by time. CRCs are 0 ("not computed", which the spec allows).
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace gustguard::view {

class McapWriter {
 public:
  // Opens `path` for writing (throws std::runtime_error naming it) and writes the Header.
  McapWriter(const std::string& path, const std::string& profile, const std::string& library);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;
  // Ids from 1. Schemas and channels go before the messages that use them.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema, const std::string& topic,
                            const std::string& message_encoding);
  void add_message(std::uint16_t channel, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                   const std::string& data);
  // Writes the last chunk, DataEnd, the summary and the footer; the file is complete after it.
  void close();

 private:
  struct ChunkIndex {
    std::uint64_t start = 0, end = 0, offset = 0, length = 0, uncompressed = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0;
  };
  void flush_chunk();
  void write(const std::string& bytes);

  std::ofstream out_;
  std::string path_;
  std::uint64_t pos_ = 0;  // [bytes] written so far
  std::vector<std::string> schema_records_, channel_records_;
  // The open chunk: its records, time range, and each channel's (log time, offset) pairs.
  std::string chunk_;
  std::uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunks_;
  std::map<std::uint16_t, std::uint64_t> counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t messages_ = 0, first_ = UINT64_MAX, last_ = 0;
  bool closed_ = false;
};

}  // namespace gustguard::view
