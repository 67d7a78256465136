// semloc's recorded dataset: a directory of CSV / TUM / JSON files described in
// docs/dataset-format.md, or the same with its sensor streams in one chunked, compressed
// binary file (sensors.bin, core/columnar.h) for long recordings. `semloc sim` writes it;
// DatasetReader replays either through the same FrameSource interface as the live
// simulator, streaming, so a real recording converted to this format runs the same
// pipeline.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/floor_plan.h"
#include "core/messages.h"

namespace semloc {

struct LaserInfo {
  double angle_min = 0, angle_increment = 0, range_min = 0, range_max = 0;
  int beams = 0;
  double mount_x = 0, mount_y = 0, mount_yaw = 0;  // LaserScan's mounting (meta.json "mount": [x, y, yaw])
};

struct DatasetMeta {
  std::string scenario;
  uint64_t seed = 0;
  double duration_s = 0;
  std::optional<EquirectCamera> camera;
  std::optional<EquirectCamera> images;  // rendered frames in images/ (their pixel grid)
  std::optional<LaserInfo> laser;
  bool imu = false;
  bool odometry = false;
  std::vector<std::string> classes;  // every class a detection may carry
  // Where the sensor streams are: CSV files, or sensors.bin (meta.json "storage": "binary";
  // absent: CSV). The values are the same either way, to the digit.
  enum class Storage { kCsv, kBinary } storage = Storage::kCsv;
};

// "csv" / "binary", and back (throws std::invalid_argument on another name).
const char* StorageName(DatasetMeta::Storage storage);
DatasetMeta::Storage StorageFromName(const std::string& name);

class ColumnarReader;
class ColumnarWriter;
struct DatasetPixelDirections;

class DatasetWriter {
 public:
  // Writes into dir (created if needed; a staging directory, see StagedDirectory). CSV
  // streams are kept in memory and written by Finish; binary ones go to dir/sensors.bin
  // as the frames come, so memory does not grow with the recording.
  DatasetWriter(DatasetMeta meta, FloorPlan map, std::string dir);
  ~DatasetWriter();
  // orientation: the truth's full orientation for groundtruth.tum (a recording's own
  // quaternion, kept as given); null: the rotation about z by truth.yaw.
  void Add(const SensorFrame& frame, const GroundTruthPose& truth, const Eigen::Quaterniond* orientation = nullptr);
  // A frame without ground truth (a recording that has none): groundtruth.tum gets no
  // line for it.
  void Add(const SensorFrame& frame);
  void AddEvent(const KidnapEvent& event);
  // Writes the rest of the files, each via a temporary name. Throws InputError on a
  // write failure.
  void Finish();

 private:
  DatasetMeta meta_;
  FloorPlan map_;
  std::string dir_;
  std::string frames_, imu_, odom_, detections_, features_, laser_, truth_, events_;
  std::unique_ptr<ColumnarWriter> binary_;
  std::unique_ptr<DatasetPixelDirections> directions_;  // binary, with a camera: its bearing predictor
};

// Counts of samples a real sensor would glitch on, skipped by the tolerant reader.
struct GlitchCounts {
  std::map<std::string, long> skipped;  // e.g. "imu.csv: non-finite value" -> 3
  long Total() const;
};

struct ReadOptions {
  // strict: every non-finite value or backwards timestamp is an error naming file and
  // line. Otherwise such sensor samples are skipped and counted (docs/dataset-format.md).
  bool strict = false;
  // The streams to read (a localizer's LocalizerTraits::consumed): the files of the
  // others are neither opened nor required, and their frames' fields stay empty.
  SensorStreams streams;
};

// images/NNNNNN.png: the camera image of frame `index`.
std::string DatasetImagePath(const std::string& dir, int64_t index);

// Reads the frame times at construction and every other stream as the frames are asked
// for, a sample ahead: memory stays flat in the recording's length. A damaged sample is
// reported (or skipped and counted) when its frame is read.
class DatasetReader : public FrameSource {
 public:
  DatasetReader(const std::string& dir, ReadOptions options = {});
  ~DatasetReader() override;
  bool Next(SensorFrame* frame) override;

  const DatasetMeta& meta() const { return meta_; }
  const FloorPlan& map() const { return map_; }
  // Complete once Next has returned false.
  const GlitchCounts& glitches() const { return glitches_; }
  size_t size() const { return frame_times_.size(); }

  class Stream;  // one sensor stream (dataset.cc)

 private:
  std::string dir_;
  ReadOptions options_;
  DatasetMeta meta_;
  FloorPlan map_;
  GlitchCounts glitches_;
  std::vector<double> frame_times_;
  std::unique_ptr<ColumnarReader> binary_;  // sensors.bin, when the streams are there
  std::vector<std::unique_ptr<Stream>> streams_;
  size_t next_ = 0;
};

// Ground truth and events, for the evaluator only (the pipeline never reads them).
// orientations: when given, each pose's quaternion as the file holds it.
std::vector<GroundTruthPose> ReadGroundTruth(const std::string& dir,
                                             std::vector<Eigen::Quaterniond>* orientations = nullptr);
std::vector<KidnapEvent> ReadEvents(const std::string& dir);

// TUM trajectory lines "t x y z qx qy qz qw" for a planar pose (rotation about z).
void AppendTumLine(std::string* out, double t, const Eigen::Vector3d& position, double yaw);
void AppendTumLine(std::string* out, double t, const Eigen::Vector3d& position, const Eigen::Quaterniond& q);
std::vector<GroundTruthPose> ReadTum(const std::string& path, std::vector<Eigen::Quaterniond>* orientations = nullptr);

// meta.json's text and back (path: for errors).
std::string DatasetMetaToJson(const DatasetMeta& meta);
DatasetMeta DatasetMetaFromJson(const std::string& text, const std::string& path);

// The floor plan as JSON (map.json) and back.
std::string FloorPlanToJson(const FloorPlan& plan);
FloorPlan FloorPlanFromJson(const std::string& text, const std::string& path);

}  // namespace semloc
