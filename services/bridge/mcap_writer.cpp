#include "mcap_writer.hpp"

#include <algorithm>
#include <stdexcept>

namespace gustguard::view {

namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";   // 8 bytes
constexpr std::size_t kChunkSize = 1 << 20;  // [bytes] of records per chunk, about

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
  kDataEnd = 0x0F,
};

// Little-endian fields (the spec's only byte order).
void u8(std::string& s, std::uint8_t v) { s += static_cast<char>(v); }
void u16(std::string& s, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void str(std::string& s, const std::string& v) {
  u32(s, static_cast<std::uint32_t>(v.size()));
  s += v;
}
std::string record(Op op, const std::string& body) {
  std::string r;
  u8(r, op);
  u64(r, body.size());
  r += body;
  return r;
}

}  // namespace

McapWriter::McapWriter(const std::string& path, const std::string& profile,
                       const std::string& library)
    : out_(path, std::ios::binary | std::ios::trunc), path_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  write(std::string(kMagic, 8));
  std::string h;
  str(h, profile);
  str(h, library);
  write(record(kHeader, h));
}

McapWriter::~McapWriter() {
  if (!closed_) {
    try {
      close();
    } catch (...) {
    }
  }
}

void McapWriter::write(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw std::runtime_error(path_ + ": write failed");
  pos_ += bytes.size();
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::string b;
  u16(b, id);
  str(b, name);
  str(b, encoding);
  str(b, data);
  schema_records_.push_back(record(kSchema, b));
  write(schema_records_.back());
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema, const std::string& topic,
                                      const std::string& message_encoding) {
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::string b;
  u16(b, id);
  u16(b, schema);
  str(b, topic);
  str(b, message_encoding);
  u32(b, 0);  // metadata: an empty map
  channel_records_.push_back(record(kChannel, b));
  write(channel_records_.back());
  counts_[id] = 0;
  return id;
}

void McapWriter::add_message(std::uint16_t channel, std::uint64_t log_time_ns,
                             std::uint64_t publish_time_ns, const std::string& data) {
  std::string b;
  u16(b, channel);
  u32(b, sequence_[channel]++);
  u64(b, log_time_ns);
  u64(b, publish_time_ns);
  b += data;
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(kMessage, b);
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  first_ = std::min(first_, log_time_ns);
  last_ = std::max(last_, log_time_ns);
  ++counts_[channel];
  ++messages_;
  if (chunk_.size() >= kChunkSize) flush_chunk();
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci;
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = pos_;
  ci.uncompressed = chunk_.size();
  std::string b;
  u64(b, chunk_start_);
  u64(b, chunk_end_);
  u64(b, chunk_.size());
  u32(b, 0);   // uncompressed CRC: not computed
  str(b, "");  // no compression
  u64(b, chunk_.size());
  b += chunk_;
  const std::string rec = record(kChunk, b);
  ci.length = rec.size();
  write(rec);
  const std::uint64_t index_start = pos_;
  for (const auto& [ch, entries] : chunk_index_) {
    std::string m;
    u16(m, ch);
    u32(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      u64(m, t);
      u64(m, off);
    }
    ci.index_offsets[ch] = pos_;
    write(record(kMessageIndex, m));
  }
  ci.index_length = pos_ - index_start;
  chunks_.push_back(ci);
  chunk_.clear();
  chunk_index_.clear();
  chunk_start_ = UINT64_MAX;
  chunk_end_ = 0;
}

void McapWriter::close() {
  if (closed_) return;
  closed_ = true;
  flush_chunk();
  std::string de;
  u32(de, 0);  // data section CRC: not computed
  write(record(kDataEnd, de));

  // Summary: each group's records, then the offsets of the groups.
  const std::uint64_t summary_start = pos_;
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const std::uint64_t start = pos_;
    for (const auto& r : records) write(r);
    groups.push_back({op, start, pos_ - start});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::string st;
  u64(st, messages_);
  u16(st, static_cast<std::uint16_t>(schema_records_.size()));
  u32(st, static_cast<std::uint32_t>(channel_records_.size()));
  u32(st, 0);  // attachments
  u32(st, 0);  // metadata
  u32(st, static_cast<std::uint32_t>(chunks_.size()));
  u64(st, messages_ ? first_ : 0);
  u64(st, messages_ ? last_ : 0);
  u32(st, static_cast<std::uint32_t>(counts_.size() * 10));
  for (const auto& [ch, n] : counts_) {
    u16(st, ch);
    u64(st, n);
  }
  group(kStatistics, {record(kStatistics, st)});
  std::vector<std::string> cis;
  for (const auto& c : chunks_) {
    std::string b;
    u64(b, c.start);
    u64(b, c.end);
    u64(b, c.offset);
    u64(b, c.length);
    u32(b, static_cast<std::uint32_t>(c.index_offsets.size() * 10));
    for (const auto& [ch, off] : c.index_offsets) {
      u16(b, ch);
      u64(b, off);
    }
    u64(b, c.index_length);
    str(b, "");
    u64(b, c.uncompressed);  // compressed size: the same, uncompressed
    u64(b, c.uncompressed);
    cis.push_back(record(kChunkIndex, b));
  }
  group(kChunkIndex, cis);
  const std::uint64_t offsets_start = pos_;
  for (const auto& g : groups) {
    std::string b;
    u8(b, g.op);
    u64(b, g.start);
    u64(b, g.length);
    write(record(kSummaryOffset, b));
  }
  std::string f;
  u64(f, summary_start);
  u64(f, offsets_start);
  u32(f, 0);  // summary CRC: not computed
  write(record(kFooter, f));
  write(std::string(kMagic, 8));
  out_.close();
  if (!out_) throw std::runtime_error(path_ + ": close failed");
}

}  // namespace gustguard::view
