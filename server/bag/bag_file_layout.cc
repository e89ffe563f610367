// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_file_layout.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <system_error>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace orchard::bag {
namespace {

// Record op codes of bag format 2.0.
constexpr uint8_t kOpFileHeader = 0x03;
constexpr uint8_t kOpIndexData = 0x04;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpChunkInfo = 0x06;
constexpr uint8_t kOpConnection = 0x07;
constexpr uint32_t kIndexEntryBytes = 12;     // sec, nsec, offset
constexpr uint32_t kChunkInfoEntryBytes = 8;  // connection id, count
// BagFileLayout::message_chunks is left empty for bags with more messages (16 bytes each).
constexpr uint64_t kMaxMessageChunks = 8000000;
constexpr uint64_t kIndexEntriesPerRead = 4096;
// ros::Header::parse refuses longer fields.
constexpr uint32_t kMaxHeaderFieldBytes = 1000000;

constexpr std::string_view kMagicPrefix = "#ROSBAG V";
constexpr std::string_view kMagic20 = "#ROSBAG V2.0\n";
constexpr std::string_view kMagic12 = "#ROSBAG V1.2\n";

using Fields = std::map<std::string, std::string, std::less<>>;

// Why a walk stopped: the file ends too early, or its bytes are wrong.
enum class Failure { kTruncated, kCorrupt };

struct WalkError {
  Failure failure;
  std::string message;
};

// Little-endian reads with the file size as the hard bound.
class BoundedFile {
 public:
  BoundedFile(std::ifstream* in, uint64_t size) : in_(in), size_(size) {}

  uint64_t size() const { return size_; }
  uint64_t position() const { return position_; }
  uint64_t remaining() const { return size_ - position_; }

  bool Seek(uint64_t position) {
    if (position > size_) return false;
    in_->clear();
    in_->seekg(static_cast<std::streamoff>(position));
    position_ = position;
    return static_cast<bool>(*in_);
  }

  bool Skip(uint64_t bytes) { return bytes <= remaining() && Seek(position_ + bytes); }

  bool Read(uint64_t bytes, std::string* out) {
    if (bytes > remaining()) return false;
    out->resize(bytes);
    in_->read(out->data(), static_cast<std::streamsize>(bytes));
    if (static_cast<uint64_t>(in_->gcount()) != bytes) return false;
    position_ += bytes;
    return true;
  }

  bool ReadU32(uint32_t* value) {
    std::string bytes;
    if (!Read(4, &bytes)) return false;
    *value = 0;
    for (int i = 3; i >= 0; --i) {
      *value = (*value << 8) | static_cast<unsigned char>(bytes[i]);
    }
    return true;
  }

 private:
  std::ifstream* in_;
  uint64_t size_;
  uint64_t position_ = 0;
};

uint64_t LittleEndian(std::string_view bytes) {
  uint64_t value = 0;
  for (size_t i = bytes.size(); i > 0; --i) {
    value = (value << 8) | static_cast<unsigned char>(bytes[i - 1]);
  }
  return value;
}

// Parses "len name=value" fields the way ros::Header::parse does.
bool ParseFields(std::string_view block, Fields* fields) {
  fields->clear();
  while (!block.empty()) {
    if (block.size() < 4) return false;
    const uint64_t length = LittleEndian(block.substr(0, 4));
    block.remove_prefix(4);
    if (length > kMaxHeaderFieldBytes || length > block.size()) return false;
    const std::string_view field = block.substr(0, length);
    block.remove_prefix(length);
    const size_t equals = field.find('=');
    if (equals == std::string_view::npos) return false;
    (*fields)[std::string(field.substr(0, equals))] = std::string(field.substr(equals + 1));
  }
  return true;
}

// A record's header, data length and the offset where its data starts.
struct RecordHead {
  Fields fields;
  uint32_t data_length = 0;
  uint64_t data_position = 0;
};

class LayoutWalker {
 public:
  explicit LayoutWalker(BoundedFile* file) : file_(*file) {}

  std::optional<WalkError> Walk(BagFileLayout* layout);

 private:
  std::optional<WalkError> ReadHeaderBlock(const std::string& what, Fields* fields);
  std::optional<WalkError> ReadRecordHead(const std::string& what, uint8_t expected_op,
                                          RecordHead* head);
  std::optional<WalkError> FixedField(const Fields& fields, const std::string& what,
                                      const char* name, size_t bytes, uint64_t* value);

  static WalkError Truncated(std::string message) {
    return {Failure::kTruncated, std::move(message)};
  }
  static WalkError Corrupt(std::string message) { return {Failure::kCorrupt, std::move(message)}; }

  BoundedFile& file_;
};

std::optional<WalkError> LayoutWalker::ReadHeaderBlock(const std::string& what, Fields* fields) {
  const uint64_t start = file_.position();
  uint32_t length = 0;
  if (!file_.ReadU32(&length)) {
    return Truncated(absl::StrCat(what, " at byte ", start, " runs past the end of the file"));
  }
  if (length > file_.remaining()) {
    return Truncated(absl::StrCat(what, " at byte ", start, " needs ", length, " bytes but only ",
                                  file_.remaining(), " remain"));
  }
  std::string block;
  if (!file_.Read(length, &block)) {
    return Truncated(absl::StrCat("read error in ", what, " at byte ", start));
  }
  if (!ParseFields(block, fields)) {
    return Corrupt(absl::StrCat(what, " at byte ", start, " has a malformed header"));
  }
  return std::nullopt;
}

std::optional<WalkError> LayoutWalker::ReadRecordHead(const std::string& what, uint8_t expected_op,
                                                      RecordHead* head) {
  const uint64_t start = file_.position();
  if (auto error = ReadHeaderBlock(what, &head->fields)) return error;
  auto op = head->fields.find("op");
  if (op == head->fields.end() || op->second.size() != 1 ||
      static_cast<uint8_t>(op->second[0]) != expected_op) {
    return Corrupt(absl::StrCat(what, " at byte ", start, " has the wrong record type"));
  }
  if (!file_.ReadU32(&head->data_length)) {
    return Truncated(absl::StrCat(what, " at byte ", start, " runs past the end of the file"));
  }
  head->data_position = file_.position();
  if (head->data_length > file_.remaining()) {
    return Truncated(absl::StrCat(what, " at byte ", start, " holds ", head->data_length,
                                  " bytes but only ", file_.remaining(), " remain"));
  }
  return std::nullopt;
}

std::optional<WalkError> LayoutWalker::FixedField(const Fields& fields, const std::string& what,
                                                  const char* name, size_t bytes, uint64_t* value) {
  auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != bytes) {
    return Corrupt(absl::StrCat(what, " lacks a valid '", name, "' field"));
  }
  *value = LittleEndian(it->second);
  return std::nullopt;
}

std::optional<WalkError> LayoutWalker::Walk(BagFileLayout* layout) {
  // File header record: where the index starts and how big it is.
  RecordHead head;
  if (!file_.Seek(kMagic20.size())) return Truncated("no file header record");
  if (auto error = ReadRecordHead("the file header record", kOpFileHeader, &head)) {
    return error;
  }
  uint64_t value = 0;
  if (auto e = FixedField(head.fields, "the file header record", "index_pos", 8,
                          &layout->index_position)) {
    return e;
  }
  if (auto e = FixedField(head.fields, "the file header record", "conn_count", 4, &value)) {
    return e;
  }
  layout->connection_count = static_cast<uint32_t>(value);
  if (auto e = FixedField(head.fields, "the file header record", "chunk_count", 4, &value)) {
    return e;
  }
  layout->chunk_count = static_cast<uint32_t>(value);
  const uint64_t chunks_start = head.data_position + head.data_length;

  if (layout->index_position == 0) {
    return Truncated(
        "its index was never written (the recording did not close "
        "cleanly; `rosbag reindex` can rebuild it)");
  }
  if (layout->index_position < chunks_start || layout->index_position > file_.size()) {
    return Truncated(absl::StrCat("the index should start at byte ", layout->index_position,
                                  " but the file has ", file_.size(), " bytes"));
  }

  // Index: connection records, then chunk-info records.
  file_.Seek(layout->index_position);
  std::map<uint32_t, std::string> topic_of_connection;
  for (uint32_t i = 0; i < layout->connection_count; ++i) {
    const std::string what = absl::StrCat("connection record ", i + 1);
    if (auto error = ReadRecordHead(what, kOpConnection, &head)) return error;
    if (auto e = FixedField(head.fields, what, "conn", 4, &value)) return e;
    auto topic = head.fields.find("topic");
    if (topic == head.fields.end() || topic->second.empty()) {
      return Corrupt(absl::StrCat(what, " has no topic"));
    }
    topic_of_connection[static_cast<uint32_t>(value)] = topic->second;
    // The data is itself a header block: the connection header.
    Fields connection_header;
    file_.Seek(head.data_position - 4);
    if (auto error = ReadHeaderBlock(what + "'s connection header", &connection_header)) {
      return error;
    }
  }

  struct ChunkRef {
    uint64_t position;
    size_t connections;  // distinct connection ids: index records after it
  };
  std::vector<ChunkRef> chunks;
  for (uint32_t i = 0; i < layout->chunk_count; ++i) {
    const std::string what = absl::StrCat("chunk info record ", i + 1);
    if (auto error = ReadRecordHead(what, kOpChunkInfo, &head)) return error;
    if (auto e = FixedField(head.fields, what, "ver", 4, &value)) return e;
    if (value != 1) {
      return Corrupt(absl::StrCat(what, " has unsupported version ", value));
    }
    ChunkRef chunk{};
    uint64_t ignored = 0;
    if (auto e = FixedField(head.fields, what, "chunk_pos", 8, &chunk.position)) {
      return e;
    }
    if (auto e = FixedField(head.fields, what, "start_time", 8, &ignored)) {
      return e;
    }
    if (auto e = FixedField(head.fields, what, "end_time", 8, &ignored)) {
      return e;
    }
    if (auto e = FixedField(head.fields, what, "count", 4, &value)) return e;
    if (value * kChunkInfoEntryBytes != head.data_length) {
      return Corrupt(
          absl::StrCat(what, " lists ", value, " connections in ", head.data_length, " bytes"));
    }
    std::string entries;
    file_.Read(head.data_length, &entries);
    std::set<uint32_t> chunk_connections;
    for (size_t at = 0; at + kChunkInfoEntryBytes <= entries.size(); at += kChunkInfoEntryBytes) {
      chunk_connections.insert(
          static_cast<uint32_t>(LittleEndian(std::string_view(entries).substr(at, 4))));
    }
    chunk.connections = chunk_connections.size();
    if (chunk.position < chunks_start || chunk.position >= layout->index_position) {
      return Corrupt(
          absl::StrCat(what, " points at byte ", chunk.position, ", outside the chunk area"));
    }
    chunks.push_back(chunk);
  }

  // Each chunk's header and the index-data records that follow its data.
  std::map<std::string, ChunkCompressionStats> compression;
  for (size_t c = 0; c < chunks.size(); ++c) {
    const std::string what = absl::StrCat("chunk ", c + 1);
    file_.Seek(chunks[c].position);
    if (auto error = ReadRecordHead(what, kOpChunk, &head)) return error;
    auto name = head.fields.find("compression");
    if (name == head.fields.end() || name->second.empty()) {
      return Corrupt(absl::StrCat(what, " has no compression field"));
    }
    if (auto e = FixedField(head.fields, what, "size", 4, &value)) return e;
    ChunkCompressionStats& stats = compression[name->second];
    stats.compression = name->second;
    ++stats.chunks;
    stats.compressed_bytes += head.data_length;
    stats.uncompressed_bytes += value;
    file_.Skip(head.data_length);
    for (size_t i = 0; i < chunks[c].connections; ++i) {
      const std::string index_what = absl::StrCat("index record ", i + 1, " of ", what);
      if (auto error = ReadRecordHead(index_what, kOpIndexData, &head)) {
        return error;
      }
      if (auto e = FixedField(head.fields, index_what, "ver", 4, &value)) {
        return e;
      }
      if (value != 1) {
        return Corrupt(absl::StrCat(index_what, " has unsupported version ", value));
      }
      if (auto e = FixedField(head.fields, index_what, "conn", 4, &value)) {
        return e;
      }
      auto topic = topic_of_connection.find(static_cast<uint32_t>(value));
      if (topic == topic_of_connection.end()) {
        return Corrupt(absl::StrCat(index_what, " names unknown connection ", value));
      }
      if (auto e = FixedField(head.fields, index_what, "count", 4, &value)) {
        return e;
      }
      if (value * kIndexEntryBytes != head.data_length) {
        return Corrupt(absl::StrCat(index_what, " lists ", value, " messages in ", head.data_length,
                                    " bytes"));
      }
      layout->indexed_messages += value;
      if (layout->indexed_messages > kMaxMessageChunks) {
        layout->message_chunks.clear();
        file_.Skip(head.data_length);
        continue;
      }
      std::vector<std::pair<int64_t, uint32_t>>& times = layout->message_chunks[topic->second];
      std::string entries;
      for (uint64_t left = value; left > 0;) {
        const uint64_t n = std::min<uint64_t>(left, kIndexEntriesPerRead);
        if (!file_.Read(n * kIndexEntryBytes, &entries)) {
          return Truncated(absl::StrCat("read error in ", index_what));
        }
        const std::string_view bytes(entries);
        for (size_t at = 0; at + kIndexEntryBytes <= bytes.size(); at += kIndexEntryBytes) {
          const auto sec = static_cast<int64_t>(LittleEndian(bytes.substr(at, 4)));
          const auto nsec = static_cast<int64_t>(LittleEndian(bytes.substr(at + 4, 4)));
          times.emplace_back(sec * 1000000000 + nsec, static_cast<uint32_t>(c));
        }
        left -= n;
      }
    }
  }
  for (auto& [topic, times] : layout->message_chunks) std::sort(times.begin(), times.end());
  for (auto& [name, stats] : compression) {
    layout->compression.push_back(std::move(stats));
  }
  layout->scanned = true;
  return std::nullopt;
}

absl::Status OpenError(const std::string& path, const std::error_code& ec) {
  const std::string message = absl::StrCat(path, ": ", ec.message());
  if (ec == std::errc::no_such_file_or_directory) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  if (ec == std::errc::permission_denied) {
    return absl::PermissionDeniedError(message);
  }
  return absl::UnavailableError(message);
}

}  // namespace

absl::StatusOr<BagFileLayout> ScanBagFileLayout(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    return OpenError(path, ec ? ec : std::make_error_code(std::errc::no_such_file_or_directory));
  }
  if (fs::is_directory(status)) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is not a ROS1 bag: it is a directory"));
  }
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return OpenError(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return OpenError(path, std::error_code(errno, std::generic_category()));
  }

  BagFileLayout layout;
  layout.file_size = size;
  if (size == 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is not a ROS1 bag: the file is empty"));
  }
  BoundedFile file(&in, size);
  std::string magic;
  file.Read(std::min<uint64_t>(size, kMagic20.size()), &magic);
  if (magic == kMagic12) {
    layout.major_version = 1;
    layout.minor_version = 2;
    return layout;  // Old format: rosbag reads it; nothing to walk here.
  }
  if (magic != kMagic20) {
    if (magic.rfind(kMagicPrefix, 0) == 0 && magic.size() == kMagic20.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, " is not a ROS1 bag this reader supports: format '",
                       magic.substr(kMagicPrefix.size(), 3), "' (expected 2.0 or 1.2)"));
    }
    if (std::string_view(kMagic20).substr(0, magic.size()) == magic &&
        magic.size() < kMagic20.size()) {
      return absl::DataLossError(
          absl::StrCat(path, " is truncated or unindexed: it ends after ", size, " bytes"));
    }
    return absl::InvalidArgumentError(
        absl::StrCat(path, " is not a ROS1 bag: it does not start with '#ROSBAG V2.0'"));
  }
  layout.major_version = 2;
  layout.minor_version = 0;

  LayoutWalker walker(&file);
  if (std::optional<WalkError> error = walker.Walk(&layout)) {
    if (error->failure == Failure::kTruncated) {
      return absl::DataLossError(
          absl::StrCat(path, " is truncated or unindexed: ", error->message));
    }
    return absl::DataLossError(absl::StrCat(path, " is corrupt: ", error->message));
  }
  return layout;
}

}  // namespace orchard::bag
