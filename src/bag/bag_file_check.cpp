#include "ceiling_lamp_nav/bag/bag_file_check.h"

#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace ceiling_lamp_nav
{
namespace
{

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
constexpr uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndex = 0x04, kOpChunk = 0x05, kOpChunkInfo = 0x06,
                  kOpConnection = 0x07;

//! Random access to the bag's bytes (memory or file).
class Source
{
public:
  virtual ~Source() = default;
  virtual uint64_t size() const = 0;
  //! false when [offset, offset + n) is not inside the bag or cannot be read
  virtual bool read(uint64_t offset, std::size_t n, std::string& out) = 0;
};

class MemorySource : public Source
{
public:
  MemorySource(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  uint64_t size() const override { return size_; }
  bool read(uint64_t offset, std::size_t n, std::string& out) override
  {
    if (offset > size_ || n > size_ - offset)
      return false;
    out.assign(reinterpret_cast<const char*>(data_) + offset, n);
    return true;
  }

private:
  const uint8_t* data_;
  std::size_t size_;
};

class FileSource : public Source
{
public:
  FileSource(std::ifstream& in, uint64_t size) : in_(in), size_(size) {}
  uint64_t size() const override { return size_; }
  bool read(uint64_t offset, std::size_t n, std::string& out) override
  {
    if (offset > size_ || n > size_ - offset)
      return false;
    out.resize(n);
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(&out[0], static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(in_.gcount()) == n;
  }

private:
  std::ifstream& in_;
  uint64_t size_;
};

template <typename T>
T little(const std::string& s)
{
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T) && i < s.size(); ++i)
    v |= static_cast<T>(static_cast<uint8_t>(s[i])) << (8 * i);
  return v;
}

//! One record: its header fields, where its data lies and where the next record starts.
struct Record
{
  uint64_t offset = 0;
  std::map<std::string, std::string> fields;
  uint8_t op = 0;
  uint64_t data_offset = 0;
  uint32_t data_size = 0;
  uint64_t next = 0;
};

//! The fields of a record header ("name=value" each after its 4-byte length).
std::string parseFields(const std::string& header, std::map<std::string, std::string>& fields)
{
  std::size_t off = 0;
  while (off < header.size())
  {
    if (header.size() - off < 4)
      return "header field length cut off";
    const uint32_t len = little<uint32_t>(header.substr(off, 4));
    off += 4;
    if (len > header.size() - off)
      return "header field of " + std::to_string(len) + " bytes runs past its header";
    const std::string field = header.substr(off, len);
    off += len;
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos || eq == 0)
      return "header field without name=value";
    fields[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return "";
}

//! Reads the record at `offset`, its header fields and data bounds; the data is not read.
std::string readRecord(Source& src, uint64_t offset, Record& r)
{
  r = Record{};
  r.offset = offset;
  std::string buf;
  if (!src.read(offset, 4, buf))
    return "record header length past the end of the file";
  const uint32_t hlen = little<uint32_t>(buf);
  if (!src.read(offset + 4, hlen, buf))
    return "record header of " + std::to_string(hlen) + " bytes runs past the end of the file";
  if (std::string e = parseFields(buf, r.fields); !e.empty())
    return e;
  const auto op = r.fields.find("op");
  if (op == r.fields.end() || op->second.size() != 1)
    return "record without a one-byte op field";
  r.op = static_cast<uint8_t>(op->second[0]);
  if (!src.read(offset + 4 + hlen, 4, buf))
    return "record data length past the end of the file";
  r.data_size = little<uint32_t>(buf);
  r.data_offset = offset + 8 + hlen;
  if (r.data_offset > src.size() || r.data_size > src.size() - r.data_offset)
    return "record data of " + std::to_string(r.data_size) + " bytes runs past the end of the file";
  r.next = r.data_offset + r.data_size;
  return "";
}

//! `name` must be present with exactly `size` bytes (0: any size).
std::string needField(const Record& r, const char* name, std::size_t size, std::string* value = nullptr)
{
  const auto it = r.fields.find(name);
  if (it == r.fields.end())
    return std::string("field '") + name + "' missing";
  if (size != 0 && it->second.size() != size)
    return std::string("field '") + name + "' has " + std::to_string(it->second.size()) + " bytes, expected " +
           std::to_string(size);
  if (value)
    *value = it->second;
  return "";
}

struct Chunk
{
  bool compressed = false;
  uint32_t size = 0;                    //!< uncompressed size
  std::map<uint32_t, uint32_t> messages;  //!< offset in the chunk -> connection (uncompressed only)
};

//! Walks the chunks and index data records from `begin` up to the index at `end`.
class BagChecker
{
public:
  explicit BagChecker(Source& src) : src_(src) {}
  std::string run();

private:
  std::string fail(uint64_t offset, const std::string& what) const
  {
    std::ostringstream os;
    os << "record at byte " << offset << ": " << what;
    return os.str();
  }
  std::string bagHeader(Record& header);
  std::string chunk(const Record& r);
  std::string chunkContents(const Record& r, const std::string& data, Chunk& c);
  std::string indexData(const Record& r, const Chunk* last);
  std::string connection(const Record& r, const std::string& data, bool in_index);
  std::string chunkInfo(const Record& r);
  std::string index();

  Source& src_;
  uint64_t index_pos_ = 0;
  uint32_t conn_count_ = 0, chunk_count_ = 0;
  std::map<uint64_t, Chunk> chunks_;
  std::set<uint32_t> index_connections_;
};

std::string BagChecker::bagHeader(Record& r)
{
  std::string buf;
  if (!src_.read(0, kMagicSize, buf) || buf != kMagic)
    return "not a rosbag 2.0 file (no \"#ROSBAG V2.0\" at its start)";
  if (std::string e = readRecord(src_, kMagicSize, r); !e.empty())
    return fail(kMagicSize, "bag header: " + e);
  if (r.op != kOpBagHeader)
    return fail(kMagicSize, "the first record is not the bag header");
  std::string v;
  for (const char* f : { "index_pos", "conn_count", "chunk_count" })
    if (std::string e = needField(r, f, f[0] == 'i' ? 8 : 4); !e.empty())
      return fail(kMagicSize, "bag header: " + e);
  index_pos_ = little<uint64_t>(r.fields["index_pos"]);
  conn_count_ = little<uint32_t>(r.fields["conn_count"]);
  chunk_count_ = little<uint32_t>(r.fields["chunk_count"]);
  if (index_pos_ == 0)
    return fail(kMagicSize, "the bag is not indexed (index_pos 0; `rosbag reindex` it)");
  if (index_pos_ < r.next || index_pos_ > src_.size())
    return fail(kMagicSize, "index_pos " + std::to_string(index_pos_) + " is not between the bag header and the end (" +
                                std::to_string(src_.size()) + " bytes)");
  return "";
}

std::string BagChecker::connection(const Record& r, const std::string& data, bool in_index)
{
  std::string conn;
  if (std::string e = needField(r, "conn", 4, &conn); !e.empty())
    return fail(r.offset, "connection: " + e);
  if (std::string e = needField(r, "topic", 0); !e.empty())
    return fail(r.offset, "connection: " + e);
  Record inner;
  if (std::string e = parseFields(data, inner.fields); !e.empty())
    return fail(r.offset, "connection data: " + e);
  for (const char* f : { "type", "md5sum" })  // topic and message_definition may be absent (rosbag's C++ recorder)
    if (std::string e = needField(inner, f, 0); !e.empty())
      return fail(r.offset, "connection data: " + e);
  if (in_index && !index_connections_.insert(little<uint32_t>(conn)).second)
    return fail(r.offset, "connection " + std::to_string(little<uint32_t>(conn)) + " listed twice in the index");
  return "";
}

std::string BagChecker::chunkContents(const Record& r, const std::string& data, Chunk& c)
{
  MemorySource inner(reinterpret_cast<const uint8_t*>(data.data()), data.size());
  uint64_t pos = 0;
  while (pos < data.size())
  {
    Record m;
    if (std::string e = readRecord(inner, pos, m); !e.empty())
      return fail(r.offset, "chunk, inner record at " + std::to_string(pos) + ": " + e);
    if (m.op == kOpMessage)
    {
      std::string conn;
      if (std::string e = needField(m, "conn", 4, &conn); !e.empty())
        return fail(r.offset, "chunk, message at " + std::to_string(pos) + ": " + e);
      if (std::string e = needField(m, "time", 8); !e.empty())
        return fail(r.offset, "chunk, message at " + std::to_string(pos) + ": " + e);
      c.messages[static_cast<uint32_t>(pos)] = little<uint32_t>(conn);
    }
    else if (m.op == kOpConnection)
    {
      std::string cdata;
      inner.read(m.data_offset, m.data_size, cdata);
      if (std::string e = connection(m, cdata, false); !e.empty())
        return fail(r.offset, "chunk, " + e);
    }
    else
      return fail(r.offset, "chunk holds a record of op " + std::to_string(m.op) + " at " + std::to_string(pos));
    pos = m.next;
  }
  return "";
}

std::string BagChecker::chunk(const Record& r)
{
  std::string compression, size;
  if (std::string e = needField(r, "compression", 0, &compression); !e.empty())
    return fail(r.offset, "chunk: " + e);
  if (std::string e = needField(r, "size", 4, &size); !e.empty())
    return fail(r.offset, "chunk: " + e);
  Chunk c;
  c.size = little<uint32_t>(size);
  if (compression == "bz2" || compression == "lz4")
  {
    c.compressed = true;  // contents not checked (header comment)
    if (r.data_size == 0)
      return fail(r.offset, "compressed chunk without data");
  }
  else if (compression == "none")
  {
    if (r.data_size != c.size)
      return fail(r.offset, "uncompressed chunk of " + std::to_string(r.data_size) + " bytes says size " +
                                std::to_string(c.size));
    std::string data;
    if (!src_.read(r.data_offset, r.data_size, data))
      return fail(r.offset, "chunk data cannot be read");
    if (std::string e = chunkContents(r, data, c); !e.empty())
      return e;
  }
  else
    return fail(r.offset, "chunk compression '" + compression + "' is not none, bz2 or lz4");
  chunks_[r.offset] = std::move(c);
  return "";
}

std::string BagChecker::indexData(const Record& r, const Chunk* last)
{
  std::string ver, conn, count;
  if (std::string e = needField(r, "ver", 4, &ver); !e.empty())
    return fail(r.offset, "index data: " + e);
  if (little<uint32_t>(ver) != 1)
    return fail(r.offset, "index data version " + std::to_string(little<uint32_t>(ver)) + ", expected 1");
  if (std::string e = needField(r, "conn", 4, &conn); !e.empty())
    return fail(r.offset, "index data: " + e);
  if (std::string e = needField(r, "count", 4, &count); !e.empty())
    return fail(r.offset, "index data: " + e);
  const uint64_t n = little<uint32_t>(count);
  if (n * 12 != r.data_size)
    return fail(r.offset, "index data of " + std::to_string(n) + " entries holds " + std::to_string(r.data_size) + " bytes");
  if (!last)
    return fail(r.offset, "index data before any chunk");
  std::string data;
  if (!src_.read(r.data_offset, r.data_size, data))
    return fail(r.offset, "index data cannot be read");
  for (uint64_t i = 0; i < n; ++i)
  {
    const uint32_t off = little<uint32_t>(data.substr(i * 12 + 8, 4));
    const auto m = last->messages.find(off);
    const bool ok = last->compressed ? off < last->size : m != last->messages.end() && m->second == little<uint32_t>(conn);
    if (!ok)
      return fail(r.offset, "index entry " + std::to_string(i) + " points at offset " + std::to_string(off) +
                                ", which is no message of connection " + std::to_string(little<uint32_t>(conn)) +
                                " in its chunk");
  }
  return "";
}

std::string BagChecker::chunkInfo(const Record& r)
{
  std::string ver, pos, count;
  if (std::string e = needField(r, "ver", 4, &ver); !e.empty())
    return fail(r.offset, "chunk info: " + e);
  if (std::string e = needField(r, "chunk_pos", 8, &pos); !e.empty())
    return fail(r.offset, "chunk info: " + e);
  for (const char* f : { "start_time", "end_time" })
    if (std::string e = needField(r, f, 8); !e.empty())
      return fail(r.offset, "chunk info: " + e);
  if (std::string e = needField(r, "count", 4, &count); !e.empty())
    return fail(r.offset, "chunk info: " + e);
  if (little<uint32_t>(ver) != 1)
    return fail(r.offset, "chunk info version " + std::to_string(little<uint32_t>(ver)) + ", expected 1");
  if (!chunks_.count(little<uint64_t>(pos)))
    return fail(r.offset, "chunk info points at byte " + std::to_string(little<uint64_t>(pos)) + ", where no chunk is");
  const uint64_t n = little<uint32_t>(count);
  if (n * 8 != r.data_size)
    return fail(r.offset, "chunk info of " + std::to_string(n) + " connections holds " + std::to_string(r.data_size) + " bytes");
  std::string data;
  if (!src_.read(r.data_offset, r.data_size, data))
    return fail(r.offset, "chunk info cannot be read");
  for (uint64_t i = 0; i < n; ++i)
    if (!index_connections_.count(little<uint32_t>(data.substr(i * 8, 4))))
      return fail(r.offset, "chunk info names connection " + std::to_string(little<uint32_t>(data.substr(i * 8, 4))) +
                                ", which the index does not hold");
  return "";
}

std::string BagChecker::index()
{
  uint64_t pos = index_pos_;
  for (uint64_t i = 0; i < uint64_t(conn_count_) + chunk_count_; ++i)
  {
    Record r;
    if (std::string e = readRecord(src_, pos, r); !e.empty())
      return fail(pos, "index: " + e);
    const bool want_connection = i < conn_count_;
    if (r.op != (want_connection ? kOpConnection : kOpChunkInfo))
      return fail(pos, std::string("index: expected a ") + (want_connection ? "connection" : "chunk info") +
                           " record (conn_count " + std::to_string(conn_count_) + ", chunk_count " +
                           std::to_string(chunk_count_) + "), found op " + std::to_string(r.op));
    std::string data;
    if (want_connection && !src_.read(r.data_offset, r.data_size, data))
      return fail(pos, "connection data cannot be read");
    if (std::string e = want_connection ? connection(r, data, true) : chunkInfo(r); !e.empty())
      return e;
    pos = r.next;
  }
  if (pos != src_.size())
    return fail(pos, std::to_string(src_.size() - pos) + " bytes after the index");
  return "";
}

std::string BagChecker::run()
{
  Record header;
  if (std::string e = bagHeader(header); !e.empty())
    return e;
  const Chunk* last = nullptr;
  for (uint64_t pos = header.next; pos < index_pos_;)
  {
    Record r;
    if (std::string e = readRecord(src_, pos, r); !e.empty())
      return fail(pos, e);
    if (r.next > index_pos_)
      return fail(pos, "record runs into the index at byte " + std::to_string(index_pos_));
    if (r.op == kOpChunk)
    {
      if (std::string e = chunk(r); !e.empty())
        return e;
      last = &chunks_[r.offset];
    }
    else if (r.op == kOpIndex)
    {
      if (std::string e = indexData(r, last); !e.empty())
        return e;
    }
    else
      return fail(pos, "op " + std::to_string(r.op) + " between the bag header and the index (expected chunks)");
    pos = r.next;
  }
  return index();
}

}  // namespace

std::string checkBagBytes(const uint8_t* data, std::size_t size)
{
  MemorySource src(data, size);
  return BagChecker(src).run();
}

std::string checkBagFile(const std::string& path)
{
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    return path + ": cannot read";
  const std::streamoff end = in.tellg();
  if (end < 0)
    return path + ": cannot read";
  FileSource src(in, static_cast<uint64_t>(end));
  const std::string e = BagChecker(src).run();
  return e.empty() ? e : path + ": " + e;
}

}  // namespace ceiling_lamp_nav
