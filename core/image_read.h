// cv::imread without its side channel. OpenCV logs a failed decode ("imread_(...): can't
// read data: ...") and libpng's default handlers print "libpng error: ..." and
// "libpng warning: ..." straight to stderr, so they came before semloc's own
// `error: file: ...` line. ReadImage reads with stderr captured and hands back what the
// decoders said, for the caller's message.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace semloc {

// The image at path (cv::imread's flags); empty when it cannot be read, or when its first
// bytes are not those of a PNG, PNM, JPEG or BMP file (which *said then says). *said gets
// the decoders' messages, one line ("" when they printed nothing). Redirects file
// descriptor 2 for the call, one call at a time (a mutex); lines other threads print in
// that window are not the decoders' and are written back to stderr after it.
cv::Mat ReadImage(const std::string& path, int flags, std::string* said);

}  // namespace semloc
