#include "core/image_read.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

namespace semloc {

cv::Mat ReadImage(const std::string& path, int flags, std::string* said) {
  said->clear();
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
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, capture)) > 0 && text.size() < 4096;) text.append(buf, n);
  std::fclose(capture);
  if (!said->empty()) text += (text.empty() ? "" : "\n") + *said;
  // One line: newlines become "; ", runs of blanks one space, trimmed, at most 300 chars.
  std::string line;
  for (char c : text) {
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
