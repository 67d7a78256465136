#include "bench/harness/options.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>

#include "core/error.h"
#include "localization/reloc/laser_image.h"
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

PipelineOptions ReadPipelineOptions(const sim::Scenario& s) {
  PipelineOptions o;
  o.filter.seed = s.seed;
  const bool images = s.sensors.images.enabled;
  o.feature_points = s.sensors.features.enabled || images;
  o.features = images ? FeatureMethod::kAkaze : FeatureMethod::kSynthetic;
  YAML::Node node = s.localization && s.localization.IsMap() ? s.localization : YAML::Node(YAML::NodeType::Map);
  sim::YamlSection l(node, "localization", s.file, s.overridden);
  // Laser MCL when the scenario has a laser and no camera; semantic MCL otherwise.
  std::string method = !s.sensors.camera.enabled && s.sensors.laser.enabled ? "laser" : "semantic";
  l.Get("method", &method);
  if (method == "laser") {
    if (!s.sensors.laser.enabled) l.Fail("method", "method: laser needs sensors.laser");
    if (!s.sensors.odometry.enabled) l.Fail("method", "method: laser needs wheel odometry (sensors.odometry)");
    o.method = LocalizationMethod::kLaser;
    o.feature_points = false;
    o.laser_height_m = s.sensors.laser.height_m;
    o.laser.field.range_max_m = s.sensors.laser.range_max_m;
  } else if (method == "semantic") {
    if (!s.sensors.camera.enabled) l.Fail("method", "method: semantic needs sensors.camera");
  } else {
    l.Fail("method", "expected 'semantic' or 'laser', found '" + method + "'");
  }
  const bool laser = o.method == LocalizationMethod::kLaser;
  // A key that does nothing for the chosen method is an error, not a silent no-op. For a
  // section, the error names its first key.
  auto fail_unused = [&](const std::string& key, const std::string& what) {
    const YAML::Node v = node[key];
    l.Fail(v.IsMap() && v.size() > 0 ? key + "." + v.begin()->first.as<std::string>() : key, what);
  };
  for (const char* key : {"laser", "reloc"})
    if (!laser && l.Has(key)) fail_unused(key, "only with method: laser (this scenario runs method: semantic)");
  for (const char* key : {"fusion", "smoothing_lambda", "bearing_sigma", "outlier_prob", "max_range", "use_odometry",
                          "features", "image_features", "tracker", "ransac"})
    if (laser && l.Has(key)) fail_unused(key, "only with method: semantic (this scenario runs method: laser)");
  sim::YamlSection lm = l.Child("laser");
  lm.Get("max_beams", &o.laser.max_beams, 1);
  lm.Get("independent_beams", &o.laser.independent_beams, 0.0);
  lm.Get("sigma_hit", &o.laser.field.sigma_hit_m, 0.0);
  lm.GetProbability("z_hit", &o.laser.field.z_hit);
  o.laser.field.z_rand = 1 - o.laser.field.z_hit;
  lm.Get("mode_radius", &o.filter.mode_radius_m, 0.0);
  lm.Get("mode_switch_ratio", &o.filter.mode_switch_ratio, 0.0);
  if (o.filter.mode_switch_ratio < 1) lm.Fail("mode_switch_ratio", "expected >= 1 (1: always the heaviest mode)");
  sim::YamlSection vf = lm.Child("verify");  // ModeVerifier
  ModeVerifierOptions& v = o.laser_verifier;
  vf.Get("enabled", &v.enabled);
  vf.Get("sigma_hit", &v.sigma_hit_m, 0.0);
  vf.Get("max_beams", &v.max_beams, 1);
  vf.Get("independent_beams", &v.independent_beams, 0.0);
  vf.Get("window_scans", &v.window_scans, 1);
  vf.GetProbability("min_mass", &v.min_mass);
  vf.Get("burn_in_scans", &v.burn_in_scans, 0);
  vf.Get("min_shared_scans", &v.min_shared_scans, 1);
  vf.Get("decide_nats", &v.decide_nats, 0.0);
  vf.Get("drop_nats", &v.drop_nats, 0.0);
  if (v.drop_nats < v.decide_nats) vf.Fail("drop_nats", "expected >= decide_nats");
  vf.Get("max_hypotheses", &v.max_hypotheses, 1);
  vf.Finish();
  lm.Finish();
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
      net = std::make_shared<const RelocationNet>(RelocationNet::Load(model));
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
  l.Get("particles", &o.filter.particles, 1);
  l.Get("initial_particles", &o.filter.initial_particles, 0);
  l.Get("threads", &o.filter.threads, 1);
  l.Get("feature_points", &o.feature_points);
  if (laser && o.feature_points) l.Fail("feature_points", "not with method: laser");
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
  if (o.image_features.ratio > 1) f.Fail("ratio", "expected a ratio in (0, 1]");
  f.Get("cross_check", &o.image_features.cross_check);
  f.Get("max_hamming", &o.image_features.max_hamming, 1);
  f.Get("akaze_threshold", &o.image_features.akaze_threshold, 0.0);
  f.Get("orb_fast_threshold", &o.image_features.orb_fast_threshold, 1);
  f.Get("fused", &o.image_features.fused);
  f.Finish();
  std::string fusion = "product";
  l.Get("fusion", &fusion);
  if (fusion == "product") o.semantic.fusion = Fusion::kProduct;
  else if (fusion == "geometric") o.semantic.fusion = Fusion::kGeometricMean;
  else l.Fail("fusion", "expected 'product' (seed Eq. 2) or 'geometric' (Eq. 3), found '" + fusion + "'");
  l.Get("smoothing_lambda", &o.semantic.smoothing_lambda, 0.0);
  l.Get("bearing_sigma", &o.semantic.bearing_sigma_rad, 0.0);
  l.GetProbability("outlier_prob", &o.semantic.outlier_prob);
  l.Get("max_range", &o.semantic.max_range_m, 0.0);
  l.GetProbability("resample_ess", &o.filter.resample_ess_fraction);
  l.Get("use_odometry", &o.use_odometry);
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
  t.Finish();
  sim::YamlSection r = l.Child("ransac");
  r.Get("iterations", &o.ransac.iterations, 1);
  r.Get("threshold_rad", &o.ransac.threshold_rad, 0.0);
  r.Finish();
  sim::YamlSection m = l.Child("motion");
  for (const char* key : {"gyro_noise", "velocity_noise", "position_noise"})
    if (laser && m.Has(key)) m.Fail(key, "the IMU motion model's; method: laser runs on odometry");
  m.GetNonNegative("gyro_noise", &o.semantic.gyro_noise_rad_sqrt_s);
  m.GetNonNegative("velocity_noise", &o.semantic.velocity_noise_m_s_sqrt_s);
  m.GetNonNegative("position_noise", &o.semantic.position_noise_m_sqrt_s);
  m.GetNonNegative("odom_alpha1", &o.filter.odometry.alpha1);
  m.GetNonNegative("odom_alpha2", &o.filter.odometry.alpha2);
  m.GetNonNegative("odom_alpha3", &o.filter.odometry.alpha3);
  m.GetNonNegative("odom_alpha4", &o.filter.odometry.alpha4);
  m.Finish();
  sim::YamlSection a = l.Child("augmented");
  a.GetProbability("alpha_slow", &o.filter.alpha_slow);
  a.GetProbability("alpha_fast", &o.filter.alpha_fast);
  a.Finish();
  // Each struct's own IsValid, reported at the key that set the violated field.
  auto key_of = [](const std::string& violated, std::initializer_list<std::pair<const char*, const char*>> fields,
                   const char* fallback) {
    for (const auto& [field, key] : fields)
      if (violated.find(field) != std::string::npos) return std::string(key);
    return std::string(fallback);
  };
  std::string error;
  if (!o.filter.IsValid(&error)) {
    l.Fail(key_of(error, {{"alpha_", "augmented"}, {"mode_radius", "laser.mode_radius"}, {"odometry", "motion"}},
                  "particles"),
           error);
  }
  if (!o.semantic.IsValid(&error)) {
    l.Fail(key_of(error, {{"bearing_sigma", "bearing_sigma"}, {"outlier_prob", "outlier_prob"},
                          {"max_range", "max_range"}, {"smoothing_lambda", "smoothing_lambda"}},
                  "motion"),
           error);
  }
  if (!o.laser.IsValid(&error)) {
    l.Fail(key_of(error, {{"max_beams", "laser.max_beams"}, {"independent_beams", "laser.independent_beams"},
                          {"sigma_hit", "laser.sigma_hit"}, {"z_hit", "laser.z_hit"}},
                  "laser"),
           error);
  }
  l.Finish();
  return o;
}

}  // namespace semloc::harness
