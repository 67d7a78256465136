#include "core/output_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace semloc {
namespace fs = std::filesystem;

namespace {

std::string& CommandLine() {
  static std::string command_line;
  return command_line;
}

// The permission bits a new file gets from the process's umask (mkstemp makes 0600).
mode_t NewFileMode() {
  static const mode_t mode = [] {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return static_cast<mode_t>(0666 & ~mask);
  }();
  return mode;
}

// lstat without following a final symlink; false when nothing is there.
bool LinkStat(const std::string& path, struct stat* st) { return ::lstat(path.c_str(), st) == 0; }

void RefuseNonRegular(const std::string& path) {
  struct stat st;
  if (!LinkStat(path, &st)) return;
  if (S_ISLNK(st.st_mode)) throw InputError(path, 0, "is a symbolic link: refusing to replace it (name the file itself)");
  if (!S_ISREG(st.st_mode)) throw InputError(path, 0, "exists and is not a regular file: refusing to replace it");
}

bool IsRealDirectory(const std::string& path) {
  struct stat st;
  return LinkStat(path, &st) && S_ISDIR(st.st_mode);
}

bool IsEmptyDirectory(const std::string& path) {
  std::error_code ec;
  return IsRealDirectory(path) && fs::is_empty(path, ec) && !ec;
}

bool CarriesMarker(const std::string& dir) {
  struct stat st;
  return IsRealDirectory(dir) && LinkStat((fs::path(dir) / kOutputMarker).string(), &st) && S_ISREG(st.st_mode);
}

std::string MarkerText() {
  char when[32] = "";
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  if (gmtime_r(&now, &utc)) std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  const nlohmann::json j = {{"written_by", "semloc"}, {"command", CommandLine()}, {"time", when}};
  // A command line need not be UTF-8: its bad bytes are replaced, not an error.
  return j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// Removes one of semloc's own staging directories: only when it carries the marker (or
// is empty, as a run killed before it wrote the marker leaves it).
void RemoveStaging(const std::string& path, const std::string& target) {
  struct stat st;
  if (!LinkStat(path, &st)) return;
  if (!CarriesMarker(path) && !IsEmptyDirectory(path)) {
    throw InputError(path, 0, "exists and was not written by semloc (no " + std::string(kOutputMarker) +
                                  "): semloc needs this name to write " + target + "; move it away first");
  }
  std::error_code ec;
  fs::remove_all(path, ec);
  if (ec) throw InputError(path, 0, "cannot remove the stale staging directory: " + ec.message());
}

void WriteMarker(const std::string& dir) { WriteFileAtomically((fs::path(dir) / kOutputMarker).string(), MarkerText()); }

fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path, ec).lexically_normal();
  return p;
}

// True when a's components begin with all of b's (b is a or holds it).
bool Within(const fs::path& a, const fs::path& b) {
  auto ia = a.begin(), ib = b.begin();
  for (; ib != b.end(); ++ia, ++ib) {
    if (ib->empty() && std::next(ib) == b.end()) return true;  // b's trailing slash
    if (ia == a.end() || *ia != *ib) return false;
  }
  return true;
}

}  // namespace

void SetOutputCommandLine(std::string command_line) { CommandLine() = std::move(command_line); }

StagedFile::StagedFile(const std::string& target) : target_(target) {
  RefuseNonRegular(target_);
  const fs::path t(target_);
  const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
  const std::string ext = t.extension().string();
  std::string name = (dir / ("." + t.stem().string() + ".tmp-XXXXXX" + ext)).string();
  std::vector<char> buffer(name.begin(), name.end());
  buffer.push_back('\0');
  fd_ = ::mkostemps(buffer.data(), static_cast<int>(ext.size()), O_CLOEXEC);
  if (fd_ < 0) {
    const std::string why = std::strerror(errno);
    throw InputError(target_, 0, "cannot write file: " + why);
  }
  temp_ = buffer.data();
}

StagedFile::~StagedFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
}

void StagedFile::Fail(const std::string& what) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(temp_.c_str());
  temp_.clear();
  throw InputError(target_, 0, what);
}

void StagedFile::Write(std::string_view bytes) {
  if (fd_ < 0) throw InputError(target_, 0, "write failed: the file is closed");
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail(std::string("write failed: ") + std::strerror(errno));
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
}

void StagedFile::Commit() {
  if (temp_.empty()) throw InputError(target_, 0, "write failed: nothing to commit");
  if (fd_ < 0) {  // written by name: open it again to flush it
    fd_ = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd_ < 0) Fail(std::string("write failed: ") + std::strerror(errno));
  }
  if (::fchmod(fd_, NewFileMode()) != 0 || ::fsync(fd_) != 0) Fail(std::string("write failed: ") + std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Fail(std::string("write failed: ") + std::strerror(errno));
  try {
    RefuseNonRegular(target_);  // again: something may have appeared there meanwhile
  } catch (const InputError&) {
    ::unlink(temp_.c_str());
    temp_.clear();
    throw;
  }
  if (::rename(temp_.c_str(), target_.c_str()) != 0) Fail(std::string("cannot rename temporary file: ") + std::strerror(errno));
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, std::string_view text) { WriteFilesAtomically({{path, text}}); }

void WriteFilesAtomically(const std::vector<std::pair<std::string, std::string_view>>& files) {
  std::vector<std::unique_ptr<StagedFile>> staged;
  for (const auto& [path, text] : files) {
    staged.push_back(std::make_unique<StagedFile>(path));
    staged.back()->Write(text);
  }
  for (auto& s : staged) s->Commit();
}

StagedDirectory::StagedDirectory(const std::string& target) : target_(target) {
  std::string t = target;
  while (t.size() > 1 && t.back() == '/') t.pop_back();
  target_ = t;
  staging_ = t + ".partial";
  struct stat st;
  if (LinkStat(target_, &st)) {
    if (S_ISLNK(st.st_mode)) throw InputError(target_, 0, "is a symbolic link: name the output directory itself");
    if (!S_ISDIR(st.st_mode)) throw InputError(target_, 0, "exists and is not a directory");
  }
  // The output replaces the directory whole, so it cannot be the current directory or
  // one that holds it.
  std::error_code ec;
  if (Within(fs::current_path(ec), Resolved(target_))) {
    throw InputError(target_, 0, "is the current directory or holds it: name a directory of its own for the output");
  }
  if (IsRealDirectory(target_) && !CarriesMarker(target_) && !IsEmptyDirectory(target_)) {
    throw InputError(target_, 0, "exists, is not empty and was not written by semloc (no " + std::string(kOutputMarker) +
                                     "): name a new or empty directory, or remove this one yourself");
  }
  RemoveStaging(target_ + ".old", target_);  // checked now, before any work is done
  RemoveStaging(staging_, target_);
  fs::create_directories(staging_, ec);
  if (ec) throw InputError(target_, 0, "cannot create output directory " + staging_ + ": " + ec.message());
  WriteMarker(staging_);
}

StagedDirectory::~StagedDirectory() {
  if (committed_ || !CarriesMarker(staging_)) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedDirectory::Commit() {
  const std::string old = target_ + ".old";
  RemoveStaging(old, target_);
  // The target may have changed while the run went on: replace it only as checked above.
  if (IsRealDirectory(target_) && !CarriesMarker(target_) && !IsEmptyDirectory(target_)) {
    throw InputError(target_, 0, "was changed during the run and was not written by semloc: left as it is");
  }
  std::error_code ec;
  const bool existed = IsRealDirectory(target_);
  if (existed) {
    fs::rename(target_, old, ec);
    if (ec) throw InputError(target_, 0, "cannot move the previous output aside: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    std::error_code back;
    if (existed) fs::rename(old, target_, back);
    throw InputError(target_, 0, "cannot move the new output into place: " + ec.message());
  }
  committed_ = true;
  if (existed && (CarriesMarker(old) || IsEmptyDirectory(old))) fs::remove_all(old, ec);
}

void PrepareOutputDirectory(const std::string& dir) {
  struct stat st;
  if (LinkStat(dir, &st) && !S_ISDIR(st.st_mode)) throw InputError(dir, 0, "exists and is not a directory");
  if (IsRealDirectory(dir) && !CarriesMarker(dir) && !IsEmptyDirectory(dir)) {
    throw InputError(dir, 0, "exists, is not empty and was not written by semloc (no " + std::string(kOutputMarker) +
                                 "): name a new or empty directory");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, 0, "cannot create the output directory: " + ec.message());
  if (!CarriesMarker(dir)) WriteMarker(dir);
}

bool IsSemlocOutput(const std::string& dir) { return CarriesMarker(dir); }

void RefuseOutputOverInputs(const std::string& output, const std::vector<std::string>& inputs, bool may_lie_inside) {
  if (output.empty()) return;
  std::string o = output;
  while (o.size() > 1 && o.back() == '/') o.pop_back();
  const std::vector<fs::path> outs = {Resolved(o), Resolved(o + ".partial"), Resolved(o + ".old")};
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    const fs::path in = Resolved(input);
    for (const fs::path& out : outs) {
      if (Within(in, out)) {
        throw InputError(output, 0, in == outs[0] ? "is the input " + input + ": name another output"
                                                  : "holds the input " + input + ": name another output");
      }
      if (!may_lie_inside && Within(out, in)) {
        throw InputError(output, 0, "lies inside the input " + input + ": name another output");
      }
    }
  }
}

}  // namespace semloc
