#include "core/image_read.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>

#include <opencv2/imgcodecs.hpp>

namespace semloc {

namespace {
// One capture at a time: two threads swapping file descriptor 2 at once (sweep cells
// loading map_server maps) could leave stderr pointing into the other's temporary file.
std::mutex capture_mutex;

// What OpenCV and libpng print: kept for the caller. Any other line captured in the
// window came from another thread and goes back to stderr.
bool DecoderLine(const std::string& line) {
  for (const char* mark : {"libpng", "imread", "OpenCV", "[ WARN", "[ERROR", "[ INFO"})
    if (line.find(mark) != std::string::npos) return true;
  return false;
}

// PNG, PNM (P1-P6, as OpenCV's PxM decoder recognises it), JPEG or BMP, by the file's
// first bytes. cv::imread picks its decoder by content, and Debian's OpenCV also hands a
// file to GDCM, which aborts the process on a damaged DICOM header (a file with "DICM"
// at byte 128 that no earlier decoder takes), and to GDAL. Those are formats no map or
// recording has.
bool KnownImageFormat(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return true;  // imread says it cannot open it
  unsigned char b[8] = {};
  const size_t n = std::fread(b, 1, sizeof b, f);
  std::fclose(f);
  const auto space = [](unsigned char c) { return c == ' ' || (c >= '\t' && c <= '\r'); };
  const bool png = n >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0;
  const bool pnm = n >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' && space(b[2]);
  const bool jpeg = n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF;
  const bool bmp = n >= 2 && b[0] == 'B' && b[1] == 'M';
  return png || pnm || jpeg || bmp;
}
}  // namespace

cv::Mat ReadImage(const std::string& path, int flags, std::string* said) {
  said->clear();
  if (!KnownImageFormat(path)) {
    *said = "not a PNG, PGM/PPM, JPEG or BMP file";
    return cv::Mat();
  }
  const std::lock_guard<std::mutex> lock(capture_mutex);
  std::fflush(stderr);
  std::cerr.flush();
  std::FILE* capture = std::tmpfile();
  const int saved = capture ? ::dup(STDERR_FILENO) : -1;
  if (saved < 0 || ::dup2(::fileno(capture), STDERR_FILENO) < 0) {
    if (saved >= 0) ::close(saved);
    if (capture) std::fclose(capture);
    return cv::imread(path, flags);  // cannot capture: read as before
  }
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    image.release();
    *said = e.what();
  }
  std::fflush(stderr);
  std::cerr.flush();
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  std::rewind(capture);
  std::string text;
  char buf[512];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, capture)) > 0 && text.size() < 65536;) text.append(buf, n);
  std::fclose(capture);
  std::string decoders, others;
  for (size_t start = 0; start < text.size();) {
    const size_t end = std::min(text.find('\n', start), text.size());
    const std::string one = text.substr(start, end - start);
    (one.find_first_not_of(" \t\r") == std::string::npos || DecoderLine(one) ? decoders : others) += one + "\n";
    start = end + 1;
  }
  if (!others.empty()) std::fputs(others.c_str(), stderr);
  if (!said->empty()) decoders += *said;
  // One line: newlines become "; ", runs of blanks one space, trimmed, at most 300 chars.
  std::string line;
  for (char c : decoders) {
    if (c == '\n' || c == '\r') {
      if (!line.empty() && line.back() != ' ') line += "; ";
    } else if (c == ' ' || c == '\t') {
      if (!line.empty() && line.back() != ' ') line += ' ';
    } else {
      line += c;
    }
  }
  while (!line.empty() && (line.back() == ' ' || line.back() == ';')) line.pop_back();
  if (line.size() > 300) line = line.substr(0, 297) + "...";
  *said = line;
  return image;
}

}  // namespace semloc
