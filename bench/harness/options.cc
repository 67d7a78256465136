#include "bench/harness/options.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "core/error.h"
#include "localization/plugin.h"
#include "localization/reloc/laser_image.h"
#include "bench/harness/reloc_scene.h"
#include "localization/reloc/relocation_net.h"
#include "sim/world/yaml_section.h"

namespace semloc::harness {

Relocalizer::Predictor RelocationNetPredictor(const RelocationNet& net) {
  return [&net](const std::vector<const LaserScan*>& scans) {
    double rotation = 0;
    const std::vector<float> image = LaserImage(scans, net.image_options(), &rotation);
    return net.Predict(image, rotation);
  };
}

Relocalizer::Predictor RelocationNetPredictor(std::shared_ptr<const RelocationNet> net) {
  return [net, predict = RelocationNetPredictor(*net)](const std::vector<const LaserScan*>& scans) {
    return predict(scans);
  };
}

namespace {

// Keys of the flat layout the filter: block replaced, and where each went (an old
// scenario file gets an error saying so, not a silent no-op).
struct MovedKey {
  const char* old_key;
  const char* new_key;
};
constexpr MovedKey kMovedKeys[] = {
    {"particles", "filter.particles"},
    {"initial_particles", "filter.initial_particles"},
    {"threads", "filter.threads"},
    {"resample_ess", "filter.resample_ess"},
    {"augmented", "filter.augmented"},
    {"motion", "filter.odometry (odom_alphaN: alphaN) or filter.semantic.imu (gyro_noise, ...)"},
    {"laser", "filter.laser (mode_switch_ratio, mode_radius: filter.mode_switch_ratio, filter.mode_radius)"},
    {"fusion", "filter.semantic.fusion"},
    {"smoothing_lambda", "filter.semantic.smoothing_lambda"},
    {"bearing_sigma", "filter.semantic.bearing_sigma"},
    {"outlier_prob", "filter.semantic.outlier_prob"},
    {"max_range", "filter.semantic.max_range"},
    {"use_odometry", "filter.semantic.use_odometry"},
};

// A key that does nothing for the chosen method is an error, not a silent no-op; for a
// section, the error names its first key.
[[noreturn]] void FailUnused(const sim::YamlSection& section, const std::string& key, const std::string& why) {
  const YAML::Node v = section.node()[key];
  section.Fail(v.IsMap() && v.size() > 0 ? key + "." + v.begin()->first.as<std::string>() : key, why);
}

// localization.filter.laser: LaserMclOptions and its ModeVerifier.
void ReadLaserModel(sim::YamlSection lm, LaserMclOptions* laser, ModeVerifierOptions* v) {
  lm.Get("max_beams", &laser->max_beams, 1);
  lm.Get("independent_beams", &laser->independent_beams, 0.0);
  lm.Get("sigma_hit", &laser->field.sigma_hit_m, 0.0);
  lm.GetProbability("z_hit", &laser->field.z_hit);
  laser->field.z_rand = 1 - laser->field.z_hit;
  lm.Get("unknown_space", &laser->field.unknown_space);
  std::string model = "likelihood_field";
  lm.Get("model", &model);
  if (model == "beam") {
    laser->model = LaserSensorModel::kBeam;
  } else if (model != "likelihood_field") {
    lm.Fail("model", "expected 'likelihood_field' or 'beam', found '" + model + "'");
  }
  const bool beam = laser->model == LaserSensorModel::kBeam;
  for (const char* key : {"z_short", "lambda_short"})
    if (!beam && lm.Has(key)) lm.Fail(key, "only with model: beam");
  if (beam && lm.Has("unknown_space")) lm.Fail("unknown_space", "only with model: likelihood_field");
  lm.GetNonNegative("z_short", &laser->z_short);
  lm.Get("lambda_short", &laser->lambda_short, 0.0);
  sim::YamlSection skip = lm.Child("beam_skip");
  skip.Get("enabled", &laser->beam_skip);
  if (laser->beam_skip && beam) skip.Fail("enabled", "only with model: likelihood_field (AMCL's likelihood_field_prob)");
  skip.Get("distance", &laser->beam_skip_distance_m, 0.0);
  skip.GetProbability("threshold", &laser->beam_skip_threshold);
  skip.GetProbability("error_threshold", &laser->beam_skip_error_threshold);
  skip.Finish();
  sim::YamlSection vf = lm.Child("verify");
  vf.Get("enabled", &v->enabled);
  vf.Get("sigma_hit", &v->sigma_hit_m, 0.0);
  vf.Get("max_beams", &v->max_beams, 1);
  vf.Get("independent_beams", &v->independent_beams, 0.0);
  vf.Get("window_scans", &v->window_scans, 1);
  vf.GetProbability("min_mass", &v->min_mass);
  vf.Get("burn_in_scans", &v->burn_in_scans, 0);
  vf.Get("min_shared_scans", &v->min_shared_scans, 1);
  vf.Get("decide_nats", &v->decide_nats, 0.0);
  vf.Get("drop_nats", &v->drop_nats, 0.0);
  if (v->drop_nats < v->decide_nats) vf.Fail("drop_nats", "expected >= decide_nats");
  vf.Get("max_hypotheses", &v->max_hypotheses, 1);
  vf.Get("separation", &v->separation_m, 0.0);
  if (std::string error; !v->IsValid(&error)) vf.Fail("enabled", error);
  vf.Finish();
  if (std::string error; !laser->IsValid(&error)) {
    for (const char* key : {"max_beams", "independent_beams", "sigma_hit", "z_hit"})
      if (error.find(key) != std::string::npos) lm.Fail(key, error);
    lm.Fail("max_beams", error);
  }
  lm.Finish();
}

// localization.filter.semantic: SemanticMclOptions (bearing likelihood, IMU motion model).
void ReadSemanticModel(sim::YamlSection sm, const FloorPlan& world, SemanticMclOptions* o, bool* use_odometry) {
  std::string fusion = o->fusion == Fusion::kProduct ? "product" : "geometric";  // the method's default
  sm.Get("fusion", &fusion);
  if (fusion == "product") o->fusion = Fusion::kProduct;
  else if (fusion == "geometric") o->fusion = Fusion::kGeometricMean;
  else sm.Fail("fusion", "expected 'product' (seed Eq. 2) or 'geometric' (Eq. 3), found '" + fusion + "'");
  sm.Get("smoothing_lambda", &o->smoothing_lambda, 0.0);
  sm.Get("bearing_sigma", &o->bearing_sigma_rad, 0.0);
  sm.GetProbability("outlier_prob", &o->outlier_prob);
  sm.Get("max_range", &o->max_range_m, 0.0);
  sm.Get("occlusion", &o->occlusion);
  sm.Get("occlusion_cell", &o->occlusion_cell_m, 0.0);
  sm.Get("occlusion_height", &o->occlusion_height_m);
  sm.Get("detection_prob", &o->detection_prob);
  sm.Get("miss_gate", &o->miss_gate_rad, 0.0);
  sm.Get("box_centre", &o->box_centre);
  sm.Get("drift_sigma", &o->drift_sigma_rad);
  sm.Get("drift_tau", &o->drift_tau_s, 0.0);
  sm.Get("use_odometry", use_odometry);
  sim::YamlSection imu = sm.Child("imu");
  imu.GetNonNegative("gyro_noise", &o->gyro_noise_rad_sqrt_s);
  imu.GetNonNegative("velocity_noise", &o->velocity_noise_m_s_sqrt_s);
  imu.GetNonNegative("position_noise", &o->position_noise_m_sqrt_s);
  imu.Get("gyro_bias_sigma", &o->gyro_bias_sigma_rad_s);
  imu.Get("gyro_bias_walk", &o->gyro_bias_walk_rad_s_sqrt_s);
  imu.Finish();
  if (std::string error; !o->IsValid(&error)) {
    for (const char* key : {"bearing_sigma", "outlier_prob", "max_range", "smoothing_lambda", "occlusion_cell",
                            "detection_prob", "miss_gate", "drift_sigma", "drift_tau"})
      if (error.find(key) != std::string::npos) sm.Fail(key, error);
    for (const char* key : {"gyro_bias_sigma", "gyro_bias_walk"})
      if (error.find(key) != std::string::npos) imu.Fail(key, error);
    sm.Fail("imu", error);
  }
  if (const double n = SemanticMcl::VisibilityTableEntries(world, *o); o->occlusion && n > SemanticMcl::kMaxVisibilityEntries) {
    sm.Fail(sm.Has("occlusion_cell") ? "occlusion_cell" : "occlusion",
            "the occlusion table would hold " + std::to_string(static_cast<long long>(n)) +
                " entries (cells x objects), over 2^28: take a larger occlusion_cell");
  }
  sm.Finish();
}

// localization.filter: FilterOptions, then the chosen method's sensor models nested under
// it (fused: both). A method's block is an error under a method without its sensor.
void ReadFilter(sim::YamlSection f, const std::string& method, bool allow_large, const FloorPlan& world,
                PipelineOptions* o) {
  FilterOptions& filter = o->filter;
  f.Get("particles", &filter.particles, 1);
  f.Get("initial_particles", &filter.initial_particles, 0);
  for (const auto& [key, n] : {std::pair<const char*, int>{"particles", filter.particles},
                               {"initial_particles", filter.initial_particles}}) {
    if (!allow_large && n > sim::kScenarioLimits.particles) {
      f.Fail(key, "expected at most " + std::to_string(sim::kScenarioLimits.particles) +
                      " (allow_large: true lifts the bound), found " + std::to_string(n));
    }
  }
  f.Get("threads", &filter.threads, 1);
  f.GetProbability("resample_ess", &filter.resample_ess_fraction);
  sim::YamlSection kld = f.Child("kld");
  kld.Get("enabled", &filter.kld);
  kld.Get("min_particles", &filter.kld_min_particles, 1);
  kld.Get("epsilon", &filter.kld_epsilon, 0.0);
  kld.Get("z", &filter.kld_z);
  if (filter.kld && filter.kld_min_particles > filter.particles) {
    kld.Fail("min_particles", "expected <= filter.particles (the most a resampling keeps)");
  }
  kld.Finish();
  std::string estimate = "neighbourhood";
  f.Get("estimate", &estimate);
  if (estimate == "clusters") {
    filter.estimator = ModeEstimator::kClusters;
  } else if (estimate != "neighbourhood") {
    f.Fail("estimate", "expected 'neighbourhood' or 'clusters' (AMCL's), found '" + estimate + "'");
  }
  const bool clusters = filter.estimator == ModeEstimator::kClusters;
  for (const char* key : {"cluster_cell_xy", "cluster_cell_theta"})
    if (!clusters && !filter.kld && f.Has(key)) f.Fail(key, "only with estimate: clusters or kld.enabled");
  f.Get("mode_radius", &filter.mode_radius_m, 0.0);
  f.Get("cluster_cell_xy", &filter.cluster_cell_xy_m, 0.0);
  f.Get("cluster_cell_theta", &filter.cluster_cell_theta_rad, 0.0);
  f.Get("mode_switch_ratio", &filter.mode_switch_ratio, 0.0);
  if (filter.mode_switch_ratio < 1) f.Fail("mode_switch_ratio", "expected >= 1 (1: always the heaviest mode)");
  f.Get("localized_mass", &filter.localized_mass, 0.0);
  if (filter.localized_mass > 1) f.Fail("localized_mass", "expected a share of the weight in (0, 1]");
  sim::YamlSection od = f.Child("odometry");
  od.GetNonNegative("alpha1", &filter.odometry.alpha1);
  od.GetNonNegative("alpha2", &filter.odometry.alpha2);
  od.GetNonNegative("alpha3", &filter.odometry.alpha3);
  od.GetNonNegative("alpha4", &filter.odometry.alpha4);
  od.Finish();
  sim::YamlSection a = f.Child("augmented");
  a.GetProbability("alpha_slow", &filter.alpha_slow);
  a.GetProbability("alpha_fast", &filter.alpha_fast);
  a.Get("only_when_lost", &filter.inject_only_when_lost);
  a.Finish();
  if (std::string error; !filter.IsValid(&error)) {
    const bool augmented = error.find("alpha_") != std::string::npos;
    const bool theta = error.find("cluster_cell_theta") != std::string::npos;
    const bool radius = error.find("mode_radius") != std::string::npos;
    f.Fail(augmented ? "augmented" : theta ? "cluster_cell_theta" : radius ? "mode_radius" : "cluster_cell_xy", error);
  }
  const bool reads_laser = method == "laser" || method == "fused", reads_bearings = method == "semantic" || method == "fused";
  if (reads_laser) {
    sim::YamlSection lm = f.Child("laser");
    if (method == "fused" && lm.Has("verify")) {
      FailUnused(lm, "verify", "only with method: laser (this scenario runs method: fused)");
    }
    ReadLaserModel(lm, &o->laser, &o->laser_verifier);
  } else {
    if (f.Has("laser")) FailUnused(f, "laser", "only with method: laser or fused (this scenario runs method: " + method + ")");
    f.Take("laser");
  }
  if (reads_bearings) {
    if (method == "fused") {
      // method: fused's own defaults (docs/scenario-format.md): a frame's bearings to box
      // centres as a geometric mean of weight 0.3, the setting that kept the fused filter
      // within the better sensor's spread on every ablation scene (docs/results.md).
      o->semantic.fusion = Fusion::kGeometricMean;
      o->semantic.smoothing_lambda = 0.3;
      o->semantic.box_centre = true;
    }
    ReadSemanticModel(f.Child("semantic"), world, &o->semantic, &o->use_odometry);
  } else {
    if (f.Has("semantic")) {
      FailUnused(f, "semantic", "only with method: semantic or fused (this scenario runs method: " + method + ")");
    }
    f.Take("semantic");
  }
  f.Finish();
}

// A YAML value as JSON: maps, sequences, null, and scalars as booleans, integers and
// numbers where they read as one (a quoted scalar stays a string).
nlohmann::json YamlToJson(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& kv : n) j[kv.first.as<std::string>()] = YamlToJson(kv.second);
    return j;
  }
  if (n.IsSequence()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& v : n) j.push_back(YamlToJson(v));
    return j;
  }
  if (!n.IsScalar()) return nullptr;
  const std::string& text = n.Scalar();
  if (n.Tag() == "!") return text;  // quoted
  if (text == "true" || text == "false") return text == "true";
  if (text == "null" || text == "~") return nullptr;
  long long integer = 0;
  if (auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), integer);
      ec == std::errc() && ptr == text.data() + text.size()) {
    return integer;
  }
  double number = 0;
  if (auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), number);
      ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(number)) {
    return number;
  }
  return text;
}

// localization.plugin: the library and its options, handed to it as JSON. The library is loaded here, so that a missing file or
// another ABI is an error naming the key before anything runs.
void ReadPlugin(sim::YamlSection p, const sim::Scenario& s, PipelineOptions* o) {
  if (!p.Has("library")) p.Fail("library", "method: plugin needs plugin.library: PATH.so (docs/plugins.md)");
  std::filesystem::path library(p.RequireString("library"));
  // Written in the scenario: relative to its folder; given by --set (or a sweep's set):
  // relative to the current directory, as reloc.model.
  const bool from_command_line = s.overridden && s.overridden->count(p.Path("library"));
  if (library.is_relative() && !s.file.empty() && !from_command_line) {
    library = std::filesystem::path(s.file).parent_path() / library;
  }
  o->plugin_library = library.lexically_normal().string();
  try {
    LoadLocalizerPlugin(o->plugin_library);
  } catch (const InputError& e) {
    p.Fail("library", e.what());
  }
  const YAML::Node options = p.Take("options");
  if (options && !options.IsNull() && !options.IsMap()) p.Fail("options", "expected a map of the plugin's options");
  o->plugin_options = options && options.IsMap() ? YamlToJson(options).dump() : "{}";
  p.Finish();
  o->feature_points = false;  // the plugin's front end is its own
}

}  // namespace

PipelineOptions ReadPipelineOptions(const sim::Scenario& s) {
  PipelineOptions o;
  o.filter.seed = s.seed;
  const bool images = s.sensors.images.enabled;
  o.feature_points = s.sensors.features.enabled || images;
  o.features = images ? FeatureMethod::kAkaze : FeatureMethod::kSynthetic;
  YAML::Node node = s.localization && s.localization.IsMap() ? s.localization : YAML::Node(YAML::NodeType::Map);
  sim::YamlSection l(node, "localization", s.file, s.overridden);
  for (const MovedKey& m : kMovedKeys)
    if (l.Has(m.old_key)) l.Fail(m.old_key, std::string("moved to localization.") + m.new_key + " (docs/scenario-format.md)");
  // Laser MCL when the scenario has a laser and no camera; semantic MCL otherwise.
  std::string method = !s.sensors.camera.enabled && s.sensors.laser.enabled ? "laser" : "semantic";
  l.Get("method", &method);
  if (method == "laser") {
    if (!s.sensors.laser.enabled) l.Fail("method", "method: laser needs sensors.laser");
    if (!s.sensors.odometry.enabled) l.Fail("method", "method: laser needs wheel odometry (sensors.odometry)");
    o.feature_points = false;
    o.laser_height_m = s.sensors.laser.height_m;
    o.laser.field.range_max_m = s.sensors.laser.range_max_m;
  } else if (method == "semantic") {
    if (!s.sensors.camera.enabled) l.Fail("method", "method: semantic needs sensors.camera");
  } else if (method == "fused") {
    if (!s.sensors.camera.enabled || !s.sensors.laser.enabled) {
      l.Fail("method", "method: fused needs sensors.camera and sensors.laser");
    }
    o.laser_height_m = s.sensors.laser.height_m;
    o.laser.field.range_max_m = s.sensors.laser.range_max_m;
  } else if (method == "plugin") {
    ReadPlugin(l.Child("plugin"), s, &o);
  } else {
    l.Fail("method", "expected 'semantic', 'laser', 'fused' or 'plugin', found '" + method + "'");
  }
  if (method != "plugin" && l.Has("plugin")) {
    FailUnused(l, "plugin", "only with method: plugin (this scenario runs method: " + method + ")");
  }
  o.method = method;
  const bool laser = o.method == "laser", bearings = o.method == "semantic" || o.method == "fused";
  if (!laser && l.Has("reloc")) {
    FailUnused(l, "reloc", std::string("only with method: laser (this scenario runs method: ") + method + ")");
  }
  for (const char* key : {"features", "image_features", "tracker", "ransac"})
    if (!bearings && l.Has(key)) FailUnused(l, key, "only with method: semantic or fused (this scenario runs method: " + method + ")");
  ReadFilter(l.Child("filter"), o.method, s.allow_large, s.world, &o);
  // Relocation-Net as the laser method's relocalizer (seed 2).
  sim::YamlSection rl = l.Child("reloc");
  RelocalizerOptions& reloc = o.relocalizer;
  rl.GetProbability("min_mode_weight", &reloc.min_mode_weight);
  rl.Get("queries", &reloc.queries, 1);
  double query_interval_s = 1.0;
  rl.Get("query_interval", &query_interval_s, 0.0);
  if (rl.Has("model")) {
    if (!laser) rl.Fail("model", "relocalization needs method: laser");
    std::string model;
    rl.Get("model", &model);
    std::shared_ptr<const RelocationNet> net;
    try {
      net = std::make_shared<const RelocationNet>(LoadModel(model));
    } catch (const InputError& e) {
      rl.Fail("model", e.what());
    }
    int scene = -1;
    for (size_t i = 0; i < net->scenes().size(); ++i)
      if (net->scenes()[i].name == s.name) scene = static_cast<int>(i);
    if (scene < 0) rl.Fail("model", "the model was not trained on scene '" + s.name + "'");
    reloc.scene = scene;
    reloc.scans = ScansForChannels(net->image_options().channels);
    reloc.query_every_scans = std::max(1, static_cast<int>(std::lround(query_interval_s * s.sensors.laser.rate_hz)));
    o.relocalizer_predictor = RelocationNetPredictor(net);
  } else {
    rl.Take("model");
  }
  rl.Get("radius", &reloc.radius_m, 0.0);
  rl.Get("half_angle", &reloc.half_angle_rad, 0.0);
  rl.GetProbability("trigger", &reloc.trigger);
  rl.Get("cooldown_scans", &reloc.cooldown_scans, 0);
  rl.GetProbability("lost_fraction", &reloc.lost_fraction);
  if (std::string error; !reloc.IsValid(&error)) {
    rl.Fail(error.find("lost_fraction") != std::string::npos ? "lost_fraction" : "model", error);
  }
  rl.Finish();
  l.Get("feature_points", &o.feature_points);
  if (!bearings && o.feature_points) l.Fail("feature_points", "not with method: " + method);
  if (l.Has("features")) {
    std::string name;
    l.Get("features", &name);
    if (!ParseFeatureMethod(name, &o.features)) {
      l.Fail("features", "expected 'akaze', 'orb' or 'synthetic', found '" + name + "'");
    }
  } else {
    l.Take("features");
  }
  if (o.feature_points && o.features == FeatureMethod::kSynthetic && !s.sensors.features.enabled) {
    l.Fail(l.Has("features") ? "features" : "feature_points", "synthetic feature points need sensors.features");
  }
  if (o.feature_points && o.features != FeatureMethod::kSynthetic && !images) {
    l.Fail("features", std::string(FeatureMethodName(o.features)) + " needs rendered images (sensors.images)");
  }
  sim::YamlSection f = l.Child("image_features");
  f.Get("max_features", &o.image_features.max_features, 8);
  f.Get("ratio", &o.image_features.ratio, 0.0);
  f.Get("cross_check", &o.image_features.cross_check);
  f.Get("max_hamming", &o.image_features.max_hamming, 1);
  f.Get("akaze_threshold", &o.image_features.akaze_threshold, 0.0);
  f.Get("orb_fast_threshold", &o.image_features.orb_fast_threshold, 1);
  f.Get("fused", &o.image_features.fused);
  if (std::string error; !o.image_features.IsValid(&error)) f.Fail("ratio", error);
  f.Finish();
  std::string init = "global";
  l.Get("init", &init);
  if (init != "global" && init != "prior") l.Fail("init", "expected 'global' or 'prior', found '" + init + "'");
  o.global_init = init == "global";
  if (l.Has("prior")) {
    const auto p = l.Numbers("prior", 3, 3);
    o.prior_x = p[0], o.prior_y = p[1], o.prior_theta = p[2];
  } else {
    l.Take("prior");
    if (!o.global_init) l.Fail("init", "init: prior needs prior: [x, y, theta]");
  }
  l.Get("prior_sigma_xy", &o.prior_sigma_xy, 0.0);
  l.Get("prior_sigma_theta", &o.prior_sigma_theta, 0.0);
  sim::YamlSection t = l.Child("tracker");
  t.Get("max_center_distance_px", &o.tracker.max_center_distance_px, 0.0);
  t.Get("max_size_ratio", &o.tracker.max_size_ratio, 1.0);
  t.Get("max_missed_frames", &o.tracker.max_missed_frames, 0);
  t.Get("min_track_length", &o.tracker.min_track_length, 1);
  t.Get("center_sigma_px", &o.tracker.center_sigma_px, 0.0);
  t.Get("velocity_sigma_px_s", &o.tracker.velocity_sigma_px_s, 0.0);
  t.Get("accel_sigma_px_s2", &o.tracker.accel_sigma_px_s2, 0.0);
  if (std::string error; !o.tracker.IsValid(&error)) t.Fail("max_center_distance_px", error);
  t.Finish();
  sim::YamlSection r = l.Child("ransac");
  r.Get("iterations", &o.ransac.iterations, 1);
  r.Get("threshold_rad", &o.ransac.threshold_rad, 0.0);
  if (std::string error; !o.ransac.IsValid(&error)) r.Fail("iterations", error);
  r.Finish();
  // Camera-only relocalization by bearing resection (localization/mcl/bearing_resection.h).
  if (!bearings && l.Has("resection")) {
    FailUnused(l, "resection", "only with method: semantic or fused (this scenario runs method: " + method + ")");
  }
  sim::YamlSection rs = l.Child("resection");
  ResectionOptions& res = o.resection;
  rs.Get("enabled", &res.enabled);
  rs.Get("max_candidates", &res.max_candidates, 1);
  rs.Get("refit_candidates", &res.refit_candidates, 0);
  rs.Get("refit_gate", &res.refit_gate_rad, 0.0);
  rs.Get("modes", &res.modes, 1);
  rs.Get("min_separation", &res.min_separation_m, 0.0);
  rs.Get("min_separation_angle", &res.min_separation_rad, 0.0);
  rs.Get("radius", &res.radius_m, 0.0);
  rs.Get("half_angle", &res.half_angle_rad, 0.0);
  rs.GetProbability("trigger", &res.trigger);
  rs.Get("cooldown_frames", &res.cooldown_frames, 0);
  rs.Get("check_frames", &res.check_frames, 0);
  rs.Get("accumulate", &res.accumulate);
  rs.GetNonNegative("confirm_nats", &res.confirm_nats);
  rs.GetProbability("lost_fraction", &res.lost_fraction);
  if (std::string error; !res.IsValid(&error)) {
    for (const char* key : {"half_angle", "trigger", "lost_fraction"})
      if (error.find(key) != std::string::npos) rs.Fail(key, error);
    rs.Fail("enabled", error);
  }
  rs.Finish();
  l.Finish();
  return o;
}

}  // namespace semloc::harness
