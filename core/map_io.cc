#include "core/map_io.h"

#include <yaml-cpp/yaml.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/csv.h"
#include "core/output_files.h"
#include "core/error.h"
#include "core/image_read.h"

namespace semloc {
namespace {

[[noreturn]] void Fail(const std::string& file, const YAML::Node& node, const std::string& key, const std::string& what) {
  throw InputError(file, node.IsDefined() ? node.Mark().line + 1 : 0, "key '" + key + "': " + what);
}

double Number(const std::string& file, const YAML::Node& node, const std::string& key) {
  try {
    const double v = node.as<double>();
    if (std::isfinite(v)) return v;
  } catch (const YAML::Exception&) {
  }
  Fail(file, node, key, "expected a finite number");
}

}  // namespace

OccupancyGrid DecodeMapImage(const cv::Mat& image, const MapServerParams& p) {
  if (image.depth() != CV_8U || image.channels() < 1 || image.channels() > 4) {
    throw InputError(p.image, 0, "expected an 8-bit grey, RGB or RGBA image");
  }
  const int n = image.channels();
  const bool has_alpha = n == 2 || n == 4;
  // map_server: alpha is averaged in with the colour in trinary mode, not in scale mode.
  const int avg = (p.mode == "trinary" || !has_alpha) ? n : n - 1;
  OccupancyGrid g;
  g.resolution_m = p.resolution_m;
  g.origin_x = p.origin_x, g.origin_y = p.origin_y, g.origin_yaw = p.origin_yaw;
  g.width = image.cols, g.height = image.rows;
  g.cells.assign(static_cast<size_t>(g.width) * g.height, OccupancyGrid::kUnknown);
  for (int j = 0; j < image.rows; ++j) {
    const uint8_t* row = image.ptr<uint8_t>(j);
    for (int i = 0; i < image.cols; ++i) {
      const uint8_t* px = row + static_cast<size_t>(i) * n;
      int sum = 0;
      for (int k = 0; k < avg; ++k) sum += px[k];
      double colour = sum / static_cast<double>(avg);
      // map_server's "alpha" is the last channel in RGB order of any multi-channel image
      // (blue for RGB: its quirk, kept), and counts only when 0 (alpha < 1.0).
      const int alpha = n == 1 ? 1 : n == 3 ? px[0] : px[n - 1];
      if (p.negate) colour = 255 - colour;
      const double occ = (255 - colour) / 255.0;
      int8_t value;
      if (occ > p.occupied_thresh) {
        value = OccupancyGrid::kOccupied;
      } else if (occ < p.free_thresh) {
        value = OccupancyGrid::kFree;
      } else if (p.mode == "trinary" || alpha < 1) {
        value = OccupancyGrid::kUnknown;
      } else {
        value = static_cast<int8_t>(1 + 98 * (occ - p.free_thresh) / (p.occupied_thresh - p.free_thresh));
      }
      g.cells[static_cast<size_t>(g.height - 1 - j) * g.width + i] = value;
    }
  }
  return g;
}

OccupancyGrid LoadMapServerMap(const std::string& yaml_path) {
  if (IsDirectory(yaml_path)) throw InputError(yaml_path, 0, "is a directory, expected a map_server YAML file");
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw InputError(yaml_path, 0, "cannot read the map file");
  } catch (const YAML::Exception& e) {
    throw InputError(yaml_path, e.mark.line + 1, e.msg);
  }
  if (!doc.IsMap()) throw InputError(yaml_path, 0, "expected a map_server YAML (image, resolution, origin, ...)");
  auto require = [&](const char* key) {
    const YAML::Node n = doc[key];
    if (!n.IsDefined()) throw InputError(yaml_path, 0, std::string("key '") + key + "': missing");
    return n;
  };
  MapServerParams p;
  const YAML::Node image = require("image");
  if (!image.IsScalar() || image.Scalar().empty()) Fail(yaml_path, image, "image", "expected a file name");
  p.image = image.Scalar();
  const YAML::Node res = require("resolution");
  p.resolution_m = Number(yaml_path, res, "resolution");
  if (!(p.resolution_m > 0)) Fail(yaml_path, res, "resolution", "expected metres per pixel > 0");
  const YAML::Node origin = require("origin");
  if (!origin.IsSequence() || origin.size() != 3) Fail(yaml_path, origin, "origin", "expected [x, y, yaw]");
  p.origin_x = Number(yaml_path, origin[0], "origin");
  p.origin_y = Number(yaml_path, origin[1], "origin");
  p.origin_yaw = Number(yaml_path, origin[2], "origin");
  const YAML::Node negate = require("negate");
  try {
    p.negate = negate.as<int>() != 0;  // map_server reads an int; 0 or 1
    if (negate.as<int>() != 0 && negate.as<int>() != 1) Fail(yaml_path, negate, "negate", "expected 0 or 1");
  } catch (const YAML::Exception&) {
    Fail(yaml_path, negate, "negate", "expected 0 or 1");
  }
  const YAML::Node occ = require("occupied_thresh"), fre = require("free_thresh");
  p.occupied_thresh = Number(yaml_path, occ, "occupied_thresh");
  p.free_thresh = Number(yaml_path, fre, "free_thresh");
  if (p.occupied_thresh < 0 || p.occupied_thresh > 1) Fail(yaml_path, occ, "occupied_thresh", "expected 0..1");
  if (p.free_thresh < 0 || p.free_thresh > p.occupied_thresh) {
    Fail(yaml_path, fre, "free_thresh", "expected 0..occupied_thresh");
  }
  if (const YAML::Node mode = doc["mode"]; mode.IsDefined()) {
    p.mode = mode.IsScalar() ? mode.Scalar() : "";
    if (p.mode != "trinary" && p.mode != "scale") {
      Fail(yaml_path, mode, "mode", "expected trinary or scale (raw is not supported)");
    }
  }
  const std::filesystem::path image_path = std::filesystem::path(yaml_path).parent_path() / p.image;
  std::string said;
  const cv::Mat pixels = ReadImage(image_path.string(), cv::IMREAD_UNCHANGED, &said);
  if (pixels.empty()) {
    Fail(yaml_path, image, "image", "cannot read image " + image_path.string() + (said.empty() ? "" : " (" + said + ")"));
  }
  if (!said.empty()) std::fprintf(stderr, "warning: %s: %s\n", image_path.string().c_str(), said.c_str());
  MapServerParams decode = p;
  decode.image = image_path.string();
  return DecodeMapImage(pixels, decode);
}

namespace {
// The shortest decimal that reads back as the same double.
std::string Exact(double v) {
  char buf[32];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}
}  // namespace

void SaveMapServerMap(const OccupancyGrid& g, const std::string& yaml_path) {
  const std::filesystem::path yaml(yaml_path);
  if (yaml.has_parent_path()) std::filesystem::create_directories(yaml.parent_path());
  const std::filesystem::path image = std::filesystem::path(yaml).replace_extension(".pgm");
  cv::Mat pixels(g.height, g.width, CV_8U);
  for (int cy = 0; cy < g.height; ++cy) {
    uint8_t* row = pixels.ptr<uint8_t>(g.height - 1 - cy);
    for (int cx = 0; cx < g.width; ++cx) {
      const int8_t v = g.at(cx, cy);
      row[cx] = v == OccupancyGrid::kOccupied ? 0 : v == OccupancyGrid::kFree ? 254 : 205;
    }
  }
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".pgm", pixels, bytes, {cv::IMWRITE_PXM_BINARY, 1})) {
    throw InputError(image.string(), 0, "cannot encode the map image");
  }
  std::string text;
  AppendF(&text, "image: %s\nresolution: %s\norigin: [%s, %s, %s]\nnegate: 0\noccupied_thresh: 0.65\n"
                 "free_thresh: 0.196\nmode: trinary\n",
          image.filename().string().c_str(), Exact(g.resolution_m).c_str(), Exact(g.origin_x).c_str(),
          Exact(g.origin_y).c_str(), Exact(g.origin_yaw).c_str());
  // Both files are written before either replaces its old version: a failure part-way
  // leaves the old pair, never a new image with the old YAML.
  WriteFilesAtomically({{image.string(), std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size())},
                        {yaml_path, text}});
}

}  // namespace semloc
