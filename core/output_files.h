// How semloc writes its outputs without ever losing a user's data.
//
// - A single file (StagedFile, WriteFileAtomically) is written under a unique temporary
//   name beside it (mkstemp: a new file, never one a symlink points at), flushed to disk
//   and renamed over the target. A target that exists and is not a regular file (a
//   device, a directory, a symlink) is refused. On any failure the temporary is removed
//   and the target is as it was.
// - An output directory (StagedDirectory) carries a marker file, `.semloc-output`. An
//   existing directory is replaced only when it is empty or carries the marker; semloc's
//   staging names (DIR.partial, DIR.old) are removed only when they carry it.
// - RefuseOutputOverInputs: an output that is, holds or lies inside one of the command's
//   inputs is refused before anything is read.
// Every refusal and write failure is an InputError naming the path.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace semloc {

// The name of the marker file in every output directory semloc writes.
inline constexpr const char* kOutputMarker = ".semloc-output";

// The command line recorded in each marker (set once by main; empty otherwise).
void SetOutputCommandLine(std::string command_line);

// A file that appears whole or not at all. Write() appends through the temporary's
// descriptor; a library that writes by name (OpenCV's VideoWriter, libtorch, rosbag)
// writes to path() instead, which keeps the target's extension.
class StagedFile {
 public:
  // Throws InputError when target exists and is not a regular file, or when the
  // temporary cannot be made in the target's directory.
  explicit StagedFile(const std::string& target);
  ~StagedFile();  // removes the temporary unless committed
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  const std::string& path() const { return temp_; }
  const std::string& target() const { return target_; }
  void Write(std::string_view bytes);  // throws InputError "write failed: ..."
  // Flushes the temporary to disk and renames it over the target; throws InputError.
  void Commit();

 private:
  void Fail(const std::string& what);  // closes and removes the temporary, throws
  std::string target_, temp_;
  int fd_ = -1;
  bool committed_ = false;
};

// Writes text to path through a StagedFile. Throws InputError when the file cannot be
// written.
void WriteFileAtomically(const std::string& path, std::string_view text);
// Several files that belong together (a map's YAML and image): every one is written to
// its temporary file before any is renamed, so a write failure leaves all of them as they
// were; then they are renamed in order, the last being the one a reader opens first.
void WriteFilesAtomically(const std::vector<std::pair<std::string, std::string_view>>& files);

// An output directory that appears whole or not at all. Everything is written into
// path() (DIR.partial/, which receives the marker first); Commit() moves an existing DIR
// aside to DIR.old, puts the new one in its place and only then removes the old one.
// Destroyed without Commit() (an error part-way), the staging directory is removed and
// DIR is as it was; killed part-way, DIR is as it was and the next run clears the stale
// DIR.partial/ (it carries the marker).
class StagedDirectory {
 public:
  // Throws InputError when DIR exists and is not a directory, is the current directory
  // or holds it, is a non-empty directory without the marker, when DIR.partial or DIR.old
  // exist without the marker, or the staging directory cannot be made.
  explicit StagedDirectory(const std::string& target);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;
  const std::string& path() const { return staging_; }
  void Commit();  // throws InputError when the directories cannot be renamed

 private:
  std::string target_, staging_;
  bool committed_ = false;
};

// An output directory that is written into in place (a sweep's, which keeps its finished
// cells): created with the marker when missing; an existing one must be empty or carry
// the marker. Throws InputError otherwise.
void PrepareOutputDirectory(const std::string& dir);

// True when dir is a directory carrying the marker.
bool IsSemlocOutput(const std::string& dir);

// Throws InputError (naming output and the input) when output -- or the staging names
// DIR.partial and DIR.old semloc would use for it -- is one of inputs, holds one or
// (unless may_lie_inside: a report written beside a run's files) lies inside one. Paths
// are compared after resolving symlinks and "..".
void RefuseOutputOverInputs(const std::string& output, const std::vector<std::string>& inputs,
                            bool may_lie_inside = false);

}  // namespace semloc
