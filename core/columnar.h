// A chunked, compressed, columnar file of named row streams: the binary layout of a
// recorded dataset (docs/dataset-format.md, "Binary storage"). Rows are grouped into
// chunks of one stream; each chunk stores its columns one after another as varints, is
// deflated with zlib and carries a CRC-32; an index at the end of the file lists every
// chunk, so a reader streams each stream chunk by chunk in bounded memory.
//
// Numbers are stored as the text a CSV file would hold: a kFixed column keeps the
// decimal digits of printf's "%.Nf", a kSignificant column those of "%.Ng". So a value
// reads back as the very double strtod would read from the CSV text -- a replay of
// either storage gives the same bytes.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace semloc {

struct ColumnType {
  enum Kind : uint8_t { kInt, kFixed, kSignificant, kString };
  Kind kind = kInt;
  int digits = 0;  // kFixed: digits after the point (0..15); kSignificant: significant digits (1..17)
};

struct ColumnSpec {
  std::string name;
  ColumnType type;
};

struct StreamSpec {
  std::string name;
  std::vector<ColumnSpec> columns;
};

// The decimal digits of printf("%.*f", digits, v) as an integer n (the text's value is
// n / 10^digits); false when v is not finite, rounds to -0, or |n| >= 2^53. Exact: the
// fast path is checked, and near a rounding tie printf itself decides.
bool FixedDigits(double v, int digits, int64_t* n);
// The same for printf("%.*g", digits, v): the text's value is mantissa / 10^exponent
// (exponent in 0..22); false when that does not hold or v is not finite or is -0.
bool SignificantDigits(double v, int digits, int64_t* mantissa, int* exponent);
// The double strtod reads from the text printf writes for v with column type t.
double CsvValue(double v, ColumnType t);

class ColumnarWriter {
 public:
  // Creates (or truncates) path. Throws InputError when it cannot.
  ColumnarWriter(std::string path, std::vector<StreamSpec> streams);
  ~ColumnarWriter();
  ColumnarWriter(const ColumnarWriter&) = delete;
  ColumnarWriter& operator=(const ColumnarWriter&) = delete;

  // The fields of stream s's next row, in column order, then EndRow(s).
  void Int(int s, long long v);
  void Double(int s, double v);
  // A kFixed field given by its digits (FixedDigits' n), when the caller has them.
  void Digits(int s, int64_t n);
  void String(int s, const std::string& v);
  void EndRow(int s);

  // Writes the partly filled chunks and the index, and closes the file. Throws InputError
  // on a write failure (the caller's staging directory keeps it from being seen).
  void Finish();

 private:
  struct Encoder;
  struct RawChunk;
  class Packer;
  void Flush(int s);                // encodes a stream's rows and hands them to the packer
  void Pack(RawChunk& chunk);       // on the packer's thread: deflate and write
  void Put(const std::string& bytes);
  void Put(const char* data, size_t size);

  std::string path_;
  std::vector<StreamSpec> streams_;
  std::vector<std::unique_ptr<Encoder>> encoders_;
  std::ofstream out_;
  uint64_t offset_ = 0;
  std::string index_;  // the chunk entries written so far
  std::string packed_;  // a deflated chunk, reused
  uint32_t chunks_ = 0;
  bool finished_ = false;
  std::unique_ptr<Packer> packer_;  // last: its thread starts once everything above exists
};

class ColumnarReader {
 public:
  // Opens path and checks its index; throws InputError naming the file when it is not a
  // whole file of this format.
  explicit ColumnarReader(std::string path);
  ~ColumnarReader();

  const std::string& path() const { return path_; }
  const std::vector<StreamSpec>& streams() const { return streams_; }
  int Find(const std::string& name) const;  // -1 when the file has no such stream
  uint64_t Rows(int s) const;

  // One stream's rows in order, a chunk in memory at a time.
  class Cursor {
   public:
    ~Cursor();
    Cursor(Cursor&&) noexcept;
    Cursor& operator=(Cursor&&) noexcept;
    bool Next();
    // A field of the current row (after a true Next), of a column of that kind.
    long long Int(size_t column) const { return *Field(ints_, column); }
    double Double(size_t column) const { return *Field(doubles_, column); }
    const std::string& String(size_t column) const;
    uint64_t row() const { return row_; }  // 1-based row of the stream (0 before Next)

   private:
    friend class ColumnarReader;
    struct Chunk;
    Cursor(const ColumnarReader* file, int stream);
    void Load(size_t chunk);
    template <typename T>
    const T* Field(const std::vector<const T*>& columns, size_t column) const {
      if (!loaded_ || column >= columns.size() || !columns[column]) NoField(column);
      return columns[column] + in_chunk_;
    }
    [[noreturn]] void NoField(size_t column) const;

    const ColumnarReader* file_;
    int stream_;
    std::unique_ptr<std::ifstream> in_;
    std::vector<size_t> chunks_;  // this stream's chunks (indices into the file's index)
    size_t next_chunk_ = 0;
    std::unique_ptr<Chunk> chunk_;  // the loaded chunk; its buffers are reused by the next
    std::vector<const long long*> ints_;   // per column: the loaded chunk's kInt / kString values, or null
    std::vector<const double*> doubles_;   // per column: its kFixed / kSignificant values, or null
    bool loaded_ = false;
    size_t in_chunk_ = 0;  // rows of the loaded chunk consumed
    uint64_t row_ = 0;
  };
  Cursor Open(int stream) const;

 private:
  struct ChunkEntry {
    int stream;
    uint64_t offset;
    uint32_t rows;
  };
  std::string path_;
  uint64_t size_ = 0, index_offset_ = 0;
  std::vector<StreamSpec> streams_;
  std::vector<ChunkEntry> index_;
};

}  // namespace semloc
