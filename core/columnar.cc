#include "core/columnar.h"

#include <zlib.h>

#include <cerrno>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "core/error.h"

namespace semloc {
namespace {

constexpr double kPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                               1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr char kFileMagic[8] = {'S', 'E', 'M', 'L', 'O', 'C', 'B', '1'};
constexpr char kChunkMagic[4] = {'C', 'H', 'N', 'K'};        // deflated
constexpr char kStoredChunkMagic[4] = {'C', 'H', 'N', 'S'};  // stored as it is
constexpr char kFooterMagic[4] = {'S', 'L', 'I', 'X'};
constexpr size_t kChunkHeader = 24, kFooter = 24;
// A chunk is cut when its encoded columns reach this size (or kChunkRows rows): small
// enough to decode at a time, large enough for deflate.
constexpr size_t kChunkBytes = 1 << 20;
constexpr uint32_t kChunkRows = 1 << 16;
// What a reader accepts: a writer never comes near these.
constexpr uint32_t kMaxRawChunk = 64u << 20;
constexpr uint64_t kMaxIndex = 256ull << 20;
constexpr uint32_t kMaxColumns = 1u << 17;

uint64_t ZigZag(int64_t v) { return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63); }
int64_t UnZigZag(uint64_t u) { return static_cast<int64_t>(u >> 1) ^ -static_cast<int64_t>(u & 1); }

void PutVarint(std::string* out, uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

template <typename T>
void PutFixed(std::string* out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // little-endian hosts only (checked in the build)
  out->append(b, sizeof(T));
}

// Bounds-checked reading of bytes that came from a file: every failure is an InputError.
class Bytes {
 public:
  Bytes(const char* data, size_t size, const std::string& path, std::string where)
      : p_(data), end_(data + size), path_(path), where_(std::move(where)) {}
  uint64_t Varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 70; shift += 7) {
      if (p_ >= end_) Fail("ends inside a number");
      const auto b = static_cast<uint8_t>(*p_++);
      if (shift == 63 && b > 1) Fail("a number does not fit 64 bits");
      v |= static_cast<uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    Fail("a number does not fit 64 bits");
  }
  template <typename T>
  T Fixed() {
    if (static_cast<size_t>(end_ - p_) < sizeof(T)) Fail("ends early");
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  std::string Text(uint64_t max) {
    const uint64_t n = Varint();
    if (n > max || n > static_cast<uint64_t>(end_ - p_)) Fail("a name is longer than the data");
    std::string s(p_, n);
    p_ += n;
    return s;
  }
  Bytes Sub(uint64_t n) {
    if (n > static_cast<uint64_t>(end_ - p_)) Fail("a column is longer than the data");
    Bytes b(p_, n, path_, where_);
    p_ += n;
    return b;
  }
  bool AtEnd() const { return p_ == end_; }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(path_, 0, where_ + ": " + what); }

 private:
  const char* p_;
  const char* end_;
  const std::string& path_;
  std::string where_;
};

// Physical columns of a logical one: a significant column keeps its mantissas and its
// exponents apart.
int PhysicalColumns(ColumnType t) { return t.kind == ColumnType::kSignificant ? 2 : 1; }

bool ValidType(ColumnType t) {
  switch (t.kind) {
    case ColumnType::kInt:
    case ColumnType::kString:
      return t.digits == 0;
    case ColumnType::kFixed:
      return t.digits >= 0 && t.digits <= 15;
    case ColumnType::kSignificant:
      return t.digits >= 1 && t.digits <= 17;
  }
  return false;
}

// The integer printf prints for v with `digits` decimals, from its text (near a tie).
bool PrintedDigits(double v, int digits, int64_t* n) {
  char text[64];
  const int len = std::snprintf(text, sizeof text, "%.*f", digits, v);
  if (len <= 0 || len >= static_cast<int>(sizeof text)) return false;
  uint64_t a = 0;
  for (const char* c = text; *c; ++c) {
    if (*c == '-' || *c == '.') continue;
    a = a * 10 + static_cast<uint64_t>(*c - '0');
    if (a >= (1ull << 53)) return false;
  }
  *n = text[0] == '-' ? -static_cast<int64_t>(a) : static_cast<int64_t>(a);
  return true;
}
}  // namespace

bool FixedDigits(double v, int digits, int64_t* n) {
  if (!std::isfinite(v) || digits < 0 || digits > 22) return false;
  const double s = kPow10[digits];  // exact
  const double p = v * s;
  if (!(std::fabs(p) < 0x1p52)) return false;
  int64_t out;
  // Below 2^40 the product's own rounding error is at most 2^-14, so when p is more than
  // 2^-12 inside the half-unit around its nearest integer r, so is the exact v * 10^digits,
  // and r is what printf prints. (p + 1.5 * 2^52) - 1.5 * 2^52 is p rounded to an integer,
  // without a libm call.) Near a tie, or above 2^40, printf's own text decides.
  const double r = (p + 0x1.8p52) - 0x1.8p52;
  if (std::fabs(p) < 0x1p40 && std::fabs(p - r) < 0.5 - 0x1p-12) {
    out = static_cast<int64_t>(r);
  } else if (!PrintedDigits(v, digits, &out)) {
    return false;
  }
  if (out == 0 && std::signbit(v)) return false;  // "-0.000" reads as -0
  *n = out;
  return true;
}

bool SignificantDigits(double v, int digits, int64_t* mantissa, int* exponent) {
  if (!std::isfinite(v) || (std::signbit(v) && v == 0) || digits < 1 || digits > 17) return false;
  if (v == 0) {
    *mantissa = 0, *exponent = 0;
    return true;
  }
  // %.Pg rounds v at the P-th digit from its leading one, whose position x is
  // floor(log10 |v|); the estimate below is corrected by the digits it gives.
  const auto lo = static_cast<uint64_t>(kPow10[digits - 1]), hi = static_cast<uint64_t>(kPow10[digits]);
  int x = static_cast<int>(std::floor(std::log10(std::fabs(v))));
  for (int tries = 0; tries < 4; ++tries) {
    const int k = digits - 1 - x;
    int64_t n;
    if (k < 0 || k > 22 || !FixedDigits(v, k, &n)) return false;
    const uint64_t a = static_cast<uint64_t>(n < 0 ? -n : n);
    if (a > hi) {
      ++x;
      continue;
    }
    if (a < lo) {
      --x;
      continue;
    }
    // a == lo may come from a value just below lo rounded up: its leading digit is one
    // place further right, and the digits there are the ones printf keeps.
    int64_t finer;
    if (a == lo && k + 1 <= 22 && FixedDigits(v, k + 1, &finer) &&
        static_cast<uint64_t>(finer < 0 ? -finer : finer) < hi) {
      *mantissa = finer, *exponent = k + 1;
      return true;
    }
    *mantissa = n, *exponent = k;
    return true;
  }
  return false;
}

double CsvValue(double v, ColumnType t) {
  char text[400];
  std::snprintf(text, sizeof text, t.kind == ColumnType::kSignificant ? "%.*g" : "%.*f", t.digits, v);
  return std::strtod(text, nullptr);
}

// ---------------------------------------------------------------- writer

struct ColumnarWriter::Encoder {
  explicit Encoder(const StreamSpec& spec) {
    for (const ColumnSpec& c : spec.columns) {
      first_physical.push_back(static_cast<int>(physical.size()));
      for (int i = 0; i < PhysicalColumns(c.type); ++i) physical.emplace_back();
      if (c.type.kind == ColumnType::kString) string_column.push_back(static_cast<int>(dictionaries.size()));
      else string_column.push_back(-1);
      if (c.type.kind == ColumnType::kString) dictionaries.emplace_back();
    }
    last.assign(physical.size(), 0);
  }
  void Delta(int p, int64_t v) {  // wrapping: lossless for any int64
    const uint64_t u = static_cast<uint64_t>(v);
    PutVarint(&physical[p], ZigZag(static_cast<int64_t>(u - last[p])));
    last[p] = u;
  }
  void Plain(int p, int64_t v) { PutVarint(&physical[p], ZigZag(v)); }
  size_t Size() const {
    size_t n = exceptions.size();
    for (const std::string& b : physical) n += b.size();
    return n;
  }
  void Clear() {
    for (std::string& b : physical) b.clear();
    for (auto& d : dictionaries) d.clear();
    last.assign(physical.size(), 0);
    exceptions.clear();
    exception_count = 0;
    rows = 0;
  }

  std::vector<int> first_physical, string_column;
  std::vector<std::string> physical;
  std::vector<uint64_t> last;
  std::vector<std::unordered_map<std::string, uint32_t>> dictionaries;
  std::string exceptions;
  uint32_t exception_count = 0, rows = 0;
  size_t column = 0;  // the next field's column in the current row
};

struct ColumnarWriter::RawChunk {
  int stream = 0;
  uint32_t rows = 0;
  std::string bytes;
};

// A thread that deflates and writes the chunks, one at a time and in the order they
// were given, while the caller encodes the next: the file's bytes are those of a serial
// writer. At most two chunks wait; their buffers are recycled.
class ColumnarWriter::Packer {
 public:
  explicit Packer(ColumnarWriter* writer) : writer_(writer), thread_([this] { Run(); }) {}
  ~Packer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  RawChunk Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return RawChunk{};
    RawChunk c = std::move(free_.back());
    free_.pop_back();
    return c;
  }
  void Give(RawChunk chunk) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return queue_.size() < 2 || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.push_back(std::move(chunk));
    changed_.notify_all();
  }
  void Drain() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Run() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      changed_.wait(lock, [&] { return stop_ || (!queue_.empty() && !error_); });
      if (stop_) return;
      RawChunk chunk = std::move(queue_.front());
      queue_.pop_front();
      busy_ = true;
      lock.unlock();
      std::exception_ptr error;
      try {
        writer_->Pack(chunk);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      busy_ = false;
      if (error) error_ = error;
      free_.push_back(std::move(chunk));
      changed_.notify_all();
    }
  }

  ColumnarWriter* writer_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<RawChunk> queue_;
  std::vector<RawChunk> free_;
  bool stop_ = false, busy_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: starts once everything above exists
};

ColumnarWriter::ColumnarWriter(std::string path, std::vector<StreamSpec> streams)
    : path_(std::move(path)), streams_(std::move(streams)) {
  for (const StreamSpec& s : streams_) {
    for (const ColumnSpec& c : s.columns)
      if (!ValidType(c.type)) throw std::logic_error("ColumnarWriter: column " + c.name + " has an invalid type");
    encoders_.push_back(std::make_unique<Encoder>(s));
  }
  out_.open(path_, std::ios::binary | std::ios::trunc);
  if (!out_) throw InputError(path_, 0, std::string("cannot create file: ") + std::strerror(errno));
  Put(std::string(kFileMagic, sizeof kFileMagic));
  packer_ = std::make_unique<Packer>(this);
}

ColumnarWriter::~ColumnarWriter() = default;

void ColumnarWriter::Put(const std::string& bytes) { Put(bytes.data(), bytes.size()); }

void ColumnarWriter::Put(const char* data, size_t size) {
  out_.write(data, static_cast<std::streamsize>(size));
  if (!out_) throw InputError(path_, 0, std::string("write failed: ") + std::strerror(errno));
  offset_ += size;
}

void ColumnarWriter::Digits(int s, int64_t n) {
  Encoder& e = *encoders_.at(s);
  const ColumnSpec& c = streams_[s].columns.at(e.column);
  if (c.type.kind != ColumnType::kFixed) throw std::logic_error("ColumnarWriter: " + c.name + " is not a fixed column");
  e.Delta(e.first_physical[e.column++], n);
}

void ColumnarWriter::Int(int s, long long v) {
  Encoder& e = *encoders_.at(s);
  const ColumnSpec& c = streams_[s].columns.at(e.column);
  if (c.type.kind != ColumnType::kInt) throw std::logic_error("ColumnarWriter: " + c.name + " is not an int column");
  e.Delta(e.first_physical[e.column++], v);
}

void ColumnarWriter::Double(int s, double v) {
  Encoder& e = *encoders_.at(s);
  const ColumnSpec& c = streams_[s].columns.at(e.column);
  const int p = e.first_physical[e.column];
  int64_t n = 0;
  int exponent = 0;
  bool exact;
  if (c.type.kind == ColumnType::kFixed) {
    exact = FixedDigits(v, c.type.digits, &n);
    if (exact) e.Delta(p, n);
    else e.Delta(p, static_cast<int64_t>(e.last[p]));  // a placeholder the exception replaces
  } else if (c.type.kind == ColumnType::kSignificant) {
    exact = SignificantDigits(v, c.type.digits, &n, &exponent);
    e.Plain(p, exact ? n : 0);
    e.Delta(p + 1, exact ? exponent : static_cast<int64_t>(e.last[p + 1]));
  } else {
    throw std::logic_error("ColumnarWriter: " + c.name + " is not a number column");
  }
  if (!exact) {  // NaN, Inf, -0, huge or tiny: the double the CSV text reads as, bit for bit
    PutVarint(&e.exceptions, e.rows);
    PutVarint(&e.exceptions, e.column);
    PutFixed<double>(&e.exceptions, CsvValue(v, c.type));
    ++e.exception_count;
  }
  ++e.column;
}

void ColumnarWriter::String(int s, const std::string& v) {
  Encoder& e = *encoders_.at(s);
  const ColumnSpec& c = streams_[s].columns.at(e.column);
  if (c.type.kind != ColumnType::kString) throw std::logic_error("ColumnarWriter: " + c.name + " is not a text column");
  auto& dict = e.dictionaries[e.string_column[e.column]];
  const auto [it, added] = dict.emplace(v, static_cast<uint32_t>(dict.size()));
  e.Plain(e.first_physical[e.column++], it->second);
}

void ColumnarWriter::EndRow(int s) {
  Encoder& e = *encoders_.at(s);
  if (e.column != streams_[s].columns.size()) {
    throw std::logic_error("ColumnarWriter: a row of " + streams_[s].name + " has " + std::to_string(e.column) +
                           " fields, expected " + std::to_string(streams_[s].columns.size()));
  }
  e.column = 0;
  if (++e.rows >= kChunkRows || e.Size() >= kChunkBytes) Flush(s);
}

void ColumnarWriter::Flush(int s) {
  Encoder& e = *encoders_[s];
  if (e.rows == 0) return;
  RawChunk chunk = packer_->Take();
  chunk.stream = s;
  chunk.rows = e.rows;
  std::string& raw = chunk.bytes;
  raw.clear();
  PutVarint(&raw, e.rows);
  for (const std::string& b : e.physical) {
    PutVarint(&raw, b.size());
    raw += b;
  }
  for (const auto& dict : e.dictionaries) {
    std::vector<const std::string*> by_index(dict.size());
    for (const auto& [text, index] : dict) by_index[index] = &text;
    PutVarint(&raw, by_index.size());
    for (const std::string* text : by_index) {
      PutVarint(&raw, text->size());
      raw += *text;
    }
  }
  PutVarint(&raw, e.exception_count);
  raw += e.exceptions;
  e.Clear();
  packer_->Give(std::move(chunk));
}

// On the packing thread, in the order the chunks were given: deflate, frame, write.
void ColumnarWriter::Pack(RawChunk& chunk) {
  const std::string& raw = chunk.bytes;
  uLongf packed_size = compressBound(raw.size());
  std::string& packed = packed_;
  packed.resize(packed_size);
  z_stream z{};
  // Run-length matches and Huffman codes only: the columns are noise-like digits and
  // runs of one value (flags, exponents, frame deltas), where deflate's full match search
  // costs twice the time for 1 % of the size (docs/performance.md, "Dataset storage").
  // Raw deflate (window bits -15): the chunk's CRC-32 already guards it, so zlib's own
  // Adler-32 would only cost time on both sides.
  if (deflateInit2(&z, Z_BEST_SPEED, Z_DEFLATED, -15, 8, Z_RLE) != Z_OK) {
    throw std::runtime_error("zlib deflateInit2 failed");
  }
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = reinterpret_cast<Bytef*>(packed.data());
  z.avail_out = static_cast<uInt>(packed.size());
  const int rc = deflate(&z, Z_FINISH);
  packed_size = z.total_out;
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("zlib deflate failed");
  // A chunk deflate shrinks by less than a fifth (the laser's ranges, the boxes) is
  // stored as it is: inflating it would cost a reader more than its bytes.
  const bool stored = packed_size * 5 > raw.size() * 4;
  if (stored) {
    packed.assign(raw);
  } else {
    packed.resize(packed_size);
  }
  packed_size = packed.size();
  std::string header(stored ? kStoredChunkMagic : kChunkMagic, 4);
  PutFixed<uint32_t>(&header, static_cast<uint32_t>(chunk.stream));
  PutFixed<uint32_t>(&header, chunk.rows);
  PutFixed<uint32_t>(&header, static_cast<uint32_t>(raw.size()));
  PutFixed<uint32_t>(&header, static_cast<uint32_t>(packed.size()));
  PutFixed<uint32_t>(&header, static_cast<uint32_t>(
                                  crc32(0, reinterpret_cast<const Bytef*>(packed.data()), packed.size())));
  PutFixed<uint32_t>(&index_, static_cast<uint32_t>(chunk.stream));
  PutFixed<uint64_t>(&index_, offset_);
  PutFixed<uint32_t>(&index_, chunk.rows);
  ++chunks_;
  Put(header);
  Put(packed.data(), packed_size);
}

void ColumnarWriter::Finish() {
  if (finished_) return;
  for (int s = 0; s < static_cast<int>(streams_.size()); ++s) {
    if (encoders_[s]->column != 0) throw std::logic_error("ColumnarWriter: a row of " + streams_[s].name + " is not ended");
    Flush(s);
  }
  packer_->Drain();  // every chunk written (or the packing thread's error rethrown)
  std::string index;
  PutVarint(&index, streams_.size());
  for (const StreamSpec& s : streams_) {
    PutVarint(&index, s.name.size());
    index += s.name;
    PutVarint(&index, s.columns.size());
    for (const ColumnSpec& c : s.columns) {
      PutVarint(&index, c.name.size());
      index += c.name;
      index.push_back(static_cast<char>(c.type.kind));
      index.push_back(static_cast<char>(c.type.digits));
    }
  }
  PutVarint(&index, chunks_);
  index += index_;
  std::string footer;
  PutFixed<uint64_t>(&footer, offset_);
  PutFixed<uint64_t>(&footer, index.size());
  PutFixed<uint32_t>(&footer, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(index.data()), index.size())));
  footer.append(kFooterMagic, sizeof kFooterMagic);
  Put(index);
  Put(footer);
  out_.close();
  if (!out_) throw InputError(path_, 0, std::string("write failed: ") + std::strerror(errno));
  finished_ = true;
}

// ---------------------------------------------------------------- reader

namespace {
void ReadAt(std::ifstream& in, uint64_t offset, uint64_t size, const std::string& path, std::string* bytes) {
  bytes->resize(size);
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(bytes->data(), static_cast<std::streamsize>(size));
  if (!in || static_cast<uint64_t>(in.gcount()) != size) throw InputError(path, 0, "read error");
}

std::string ReadAt(std::ifstream& in, uint64_t offset, uint64_t size, const std::string& path) {
  std::string bytes;
  ReadAt(in, offset, size, path, &bytes);
  return bytes;
}
// Raw deflate into exactly out->size() bytes; false on damaged data or another size.
bool Inflate(const std::string& packed, std::string* out) {
  z_stream z{};
  if (inflateInit2(&z, -15) != Z_OK) return false;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(packed.data()));
  z.avail_in = static_cast<uInt>(packed.size());
  z.next_out = reinterpret_cast<Bytef*>(out->data());
  z.avail_out = static_cast<uInt>(out->size());
  const int rc = inflate(&z, Z_FINISH);
  const bool ok = rc == Z_STREAM_END && z.total_out == out->size() && z.avail_in == 0;
  inflateEnd(&z);
  return ok;
}
}  // namespace

ColumnarReader::ColumnarReader(std::string path) : path_(std::move(path)) {
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw InputError(path_, 0, std::string("cannot open file: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw InputError(path_, 0, "cannot read its size");
  size_ = static_cast<uint64_t>(end);
  if (size_ < sizeof kFileMagic + kFooter || ReadAt(in, 0, sizeof kFileMagic, path_) != std::string(kFileMagic, 8)) {
    throw InputError(path_, 0, "not a semloc binary dataset file (no SEMLOCB1 header)");
  }
  const std::string footer = ReadAt(in, size_ - kFooter, kFooter, path_);
  Bytes f(footer.data(), footer.size(), path_, "footer");
  index_offset_ = f.Fixed<uint64_t>();
  const uint64_t index_size = f.Fixed<uint64_t>();
  const uint32_t crc = f.Fixed<uint32_t>();
  if (footer.compare(20, 4, kFooterMagic, 4) != 0 || index_offset_ < sizeof kFileMagic ||
      index_size > kMaxIndex || index_offset_ > size_ - kFooter || index_size != size_ - kFooter - index_offset_) {
    throw InputError(path_, 0, "the file is cut short or damaged (its footer does not frame an index)");
  }
  const std::string index = ReadAt(in, index_offset_, index_size, path_);
  if (crc32(0, reinterpret_cast<const Bytef*>(index.data()), index.size()) != crc) {
    throw InputError(path_, 0, "damaged index (CRC-32 mismatch)");
  }
  Bytes b(index.data(), index.size(), path_, "index");
  const uint64_t streams = b.Varint();
  if (streams > 64) b.Fail("more than 64 streams");
  std::set<std::string> names;
  for (uint64_t s = 0; s < streams; ++s) {
    StreamSpec spec;
    spec.name = b.Text(256);
    if (!names.insert(spec.name).second) b.Fail("stream '" + spec.name + "' twice");
    const uint64_t columns = b.Varint();
    if (columns > kMaxColumns) b.Fail("stream '" + spec.name + "' has too many columns");
    for (uint64_t c = 0; c < columns; ++c) {
      ColumnSpec column;
      column.name = b.Text(256);
      const auto kind = b.Fixed<uint8_t>();
      column.type.digits = b.Fixed<uint8_t>();
      if (kind > ColumnType::kString) b.Fail("column '" + column.name + "': unknown type");
      column.type.kind = static_cast<ColumnType::Kind>(kind);
      if (!ValidType(column.type)) b.Fail("column '" + column.name + "': invalid digits");
      spec.columns.push_back(std::move(column));
    }
    streams_.push_back(std::move(spec));
  }
  const uint64_t chunks = b.Varint();
  if (chunks > index_offset_ / kChunkHeader) b.Fail("more chunks than the file can hold");
  uint64_t next = sizeof kFileMagic;
  for (uint64_t k = 0; k < chunks; ++k) {
    ChunkEntry e{static_cast<int>(b.Fixed<uint32_t>()), b.Fixed<uint64_t>(), b.Fixed<uint32_t>()};
    if (e.stream < 0 || e.stream >= static_cast<int>(streams_.size()) || e.offset < next ||
        e.offset > index_offset_ - kChunkHeader || e.rows == 0 || e.rows > kChunkRows) {
      b.Fail("chunk " + std::to_string(k) + " is out of place");
    }
    next = e.offset + kChunkHeader;
    index_.push_back(e);
  }
  if (!b.AtEnd()) b.Fail("bytes after the chunk list");
}

ColumnarReader::~ColumnarReader() = default;

int ColumnarReader::Find(const std::string& name) const {
  for (size_t s = 0; s < streams_.size(); ++s)
    if (streams_[s].name == name) return static_cast<int>(s);
  return -1;
}

uint64_t ColumnarReader::Rows(int s) const {
  uint64_t n = 0;
  for (const ChunkEntry& e : index_) n += e.stream == s ? e.rows : 0;
  return n;
}

struct ColumnarReader::Cursor::Chunk {
  uint32_t rows = 0;
  std::vector<std::vector<long long>> ints;   // per column: kInt values, kString indices
  std::vector<std::vector<double>> doubles;   // per column: kFixed, kSignificant values
  std::vector<std::vector<std::string>> dictionaries;  // per column: kString texts
  std::string packed, raw;                    // the chunk's bytes
  std::vector<long long> mantissas, exponents;  // a kSignificant column's parts
};

ColumnarReader::Cursor ColumnarReader::Open(int stream) const { return Cursor(this, stream); }

ColumnarReader::Cursor::Cursor(const ColumnarReader* file, int stream)
    : file_(file), stream_(stream), in_(std::make_unique<std::ifstream>(file->path_, std::ios::binary)),
      chunk_(std::make_unique<Chunk>()) {
  if (!*in_) throw InputError(file->path_, 0, std::string("cannot open file: ") + std::strerror(errno));
  for (size_t k = 0; k < file->index_.size(); ++k)
    if (file->index_[k].stream == stream) chunks_.push_back(k);
}

ColumnarReader::Cursor::~Cursor() = default;
ColumnarReader::Cursor::Cursor(Cursor&&) noexcept = default;
ColumnarReader::Cursor& ColumnarReader::Cursor::operator=(Cursor&&) noexcept = default;

void ColumnarReader::Cursor::Load(size_t k) {
  loaded_ = false;
  const ChunkEntry& entry = file_->index_[k];
  const std::string& path = file_->path_;
  const StreamSpec& spec = file_->streams_[stream_];
  const std::string where = spec.name + " chunk at byte " + std::to_string(entry.offset);
  Chunk& chunk = *chunk_;
  ReadAt(*in_, entry.offset, kChunkHeader, path, &chunk.packed);
  const std::string header = chunk.packed;
  Bytes h(header.data(), header.size(), path, where);
  h.Fixed<uint32_t>();
  const uint32_t stream = h.Fixed<uint32_t>(), rows = h.Fixed<uint32_t>(), raw_size = h.Fixed<uint32_t>(),
                 packed_size = h.Fixed<uint32_t>(), crc = h.Fixed<uint32_t>();
  const bool stored = header.compare(0, 4, kStoredChunkMagic, 4) == 0;
  if ((!stored && header.compare(0, 4, kChunkMagic, 4) != 0) || stream != static_cast<uint32_t>(stream_) ||
      rows != entry.rows || raw_size > kMaxRawChunk || (stored && packed_size != raw_size) ||
      packed_size > file_->index_offset_ - entry.offset - kChunkHeader) {
    h.Fail("damaged chunk header");
  }
  ReadAt(*in_, entry.offset + kChunkHeader, packed_size, path, &chunk.packed);
  if (crc32(0, reinterpret_cast<const Bytef*>(chunk.packed.data()), chunk.packed.size()) != crc) {
    h.Fail("damaged (CRC-32 mismatch)");
  }
  if (stored) {
    chunk.raw.swap(chunk.packed);
  } else {
    chunk.raw.resize(raw_size);
    if (!Inflate(chunk.packed, &chunk.raw)) h.Fail("damaged (does not inflate to its size)");
  }
  Bytes b(chunk.raw.data(), chunk.raw.size(), path, where);
  chunk.rows = rows;
  if (b.Varint() != rows) b.Fail("row count differs from its header");
  const size_t n = spec.columns.size();
  chunk.ints.resize(n), chunk.doubles.resize(n), chunk.dictionaries.resize(n);
  // A column's rows into out[r] = convert(value), value undone from its differences (delta).
  auto decode = [&](bool delta, auto* out, auto convert) {
    Bytes column = b.Sub(b.Varint());
    out->resize(rows);
    uint64_t last = 0;
    for (uint32_t r = 0; r < rows; ++r) {
      const int64_t x = UnZigZag(column.Varint());
      (*out)[r] = convert(delta ? static_cast<int64_t>(last += static_cast<uint64_t>(x)) : x);
    }
    if (!column.AtEnd()) column.Fail("a column holds more than its rows");
  };
  const auto same = [](int64_t v) { return static_cast<long long>(v); };
  for (size_t c = 0; c < n; ++c) {
    const ColumnType t = spec.columns[c].type;
    if (t.kind == ColumnType::kInt || t.kind == ColumnType::kString) {
      decode(t.kind == ColumnType::kInt, &chunk.ints[c], same);
    } else if (t.kind == ColumnType::kFixed) {
      const double scale = kPow10[t.digits];
      decode(true, &chunk.doubles[c], [scale](int64_t v) { return static_cast<double>(v) / scale; });
    } else {
      decode(false, &chunk.mantissas, same);
      decode(true, &chunk.exponents, same);
      chunk.doubles[c].resize(rows);
      for (uint32_t r = 0; r < rows; ++r) {
        const int64_t e = chunk.exponents[r];
        if (e < 0 || e > 22) b.Fail("column '" + spec.columns[c].name + "': exponent out of range");
        chunk.doubles[c][r] = static_cast<double>(chunk.mantissas[r]) / kPow10[e];
      }
    }
  }
  for (size_t c = 0; c < n; ++c) {
    if (spec.columns[c].type.kind != ColumnType::kString) continue;
    const uint64_t count = b.Varint();
    if (count > rows) b.Fail("column '" + spec.columns[c].name + "': more texts than rows");
    chunk.dictionaries[c].clear();
    for (uint64_t i = 0; i < count; ++i) chunk.dictionaries[c].push_back(b.Text(1 << 16));
    for (long long i : chunk.ints[c])
      if (i < 0 || static_cast<uint64_t>(i) >= count) b.Fail("column '" + spec.columns[c].name + "': no such text");
  }
  const uint64_t exceptions = b.Varint();
  if (exceptions > static_cast<uint64_t>(rows) * n) b.Fail("more exceptional values than fields");
  for (uint64_t i = 0; i < exceptions; ++i) {
    const uint64_t r = b.Varint(), c = b.Varint();
    const double v = b.Fixed<double>();
    if (r >= rows || c >= n || chunk.doubles[c].empty()) b.Fail("an exceptional value is out of place");
    chunk.doubles[c][r] = v;
  }
  if (!b.AtEnd()) b.Fail("bytes after its values");
  ints_.assign(n, nullptr), doubles_.assign(n, nullptr);
  for (size_t c = 0; c < n; ++c) {
    const ColumnType::Kind kind = spec.columns[c].type.kind;
    if (kind == ColumnType::kInt || kind == ColumnType::kString) ints_[c] = chunk.ints[c].data();
    else doubles_[c] = chunk.doubles[c].data();
  }
  loaded_ = true;
  in_chunk_ = 0;
}

bool ColumnarReader::Cursor::Next() {
  if (loaded_ && in_chunk_ + 1 < chunk_->rows) {
    ++in_chunk_, ++row_;
    return true;
  }
  loaded_ = false;
  if (next_chunk_ >= chunks_.size()) return false;
  Load(chunks_[next_chunk_++]);
  ++row_;
  return true;
}

void ColumnarReader::Cursor::NoField(size_t column) const {
  throw std::logic_error("ColumnarReader::Cursor: no field " + std::to_string(column) +
                         (loaded_ ? " of that kind" : ": no current row"));
}

const std::string& ColumnarReader::Cursor::String(size_t c) const {
  return chunk_->dictionaries.at(c).at(static_cast<size_t>(*Field(ints_, c)));
}

}  // namespace semloc
