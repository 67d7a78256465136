#include "localization/reloc/relocation_net.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "localization/core/error.h"

namespace semloc {
namespace {

constexpr const char* kFormat = "semloc-relocation-net-1";

struct Net : torch::nn::Module {
  Net(int channels, int size_px, int scenes) {
    const int widths[5] = {64, 128, 192, 128, 64};
    const int kernels[5] = {7, 5, 5, 3, 3};
    int in = channels, size = size_px;
    for (int i = 0; i < 5; ++i) {
      conv.push_back(register_module("conv" + std::to_string(i + 1),
                                     torch::nn::Conv2d(torch::nn::Conv2dOptions(in, widths[i], kernels[i])
                                                           .stride(2)
                                                           .padding(kernels[i] / 2)
                                                           .bias(false))));
      norm.push_back(register_module("norm" + std::to_string(i + 1), torch::nn::BatchNorm2d(widths[i])));
      in = widths[i];
      size = (size + 1) / 2;
    }
    const int flat = in * size * size;
    fc1 = register_module("fc1", torch::nn::Linear(flat, 256));
    fc2 = register_module("fc2", torch::nn::Linear(256, 128));
    fc3 = register_module("fc3", torch::nn::Linear(128, 64));
    pose = register_module("pose", torch::nn::Linear(64, 4));
    scene = register_module("scene", torch::nn::Linear(64, std::max(1, scenes)));
  }
  std::pair<torch::Tensor, torch::Tensor> forward(torch::Tensor x) {
    for (size_t i = 0; i < conv.size(); ++i) {
      x = torch::max_pool2d(torch::leaky_relu(norm[i]->forward(conv[i]->forward(x)), 0.01), 3, 1, 1);
    }
    x = x.flatten(1);
    x = torch::leaky_relu(fc1->forward(x), 0.01);
    x = torch::leaky_relu(fc2->forward(x), 0.01);
    x = torch::leaky_relu(fc3->forward(x), 0.01);
    return {pose->forward(x), scene->forward(x)};
  }
  std::vector<torch::nn::Conv2d> conv;
  std::vector<torch::nn::BatchNorm2d> norm;
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, fc3{nullptr}, pose{nullptr}, scene{nullptr};
};

}  // namespace

struct RelocationNet::Impl {
  LaserImageOptions image;
  std::vector<SceneBounds> scenes;
  std::shared_ptr<Net> net;

  // Targets normalised to [-1, 1] by the scene's extent.
  double Scale(int s) const {
    const SceneBounds& b = scenes[s];
    return std::max(b.x_max - b.x_min, b.y_max - b.y_min) / 2;
  }
  std::pair<double, double> Centre(int s) const {
    const SceneBounds& b = scenes[s];
    return {(b.x_min + b.x_max) / 2, (b.y_min + b.y_max) / 2};
  }
  torch::Tensor Batch(const std::vector<RelocSample>& samples, const std::vector<int64_t>& index, torch::Tensor* pose,
                      torch::Tensor* scene) const {
    const int64_t n = static_cast<int64_t>(index.size());
    const int S = image.size_px;
    torch::Tensor x = torch::empty({n, image.channels, S, S});
    *pose = torch::empty({n, 4});
    *scene = torch::empty({n}, torch::kLong);
    float* xp = x.data_ptr<float>();
    float* pp = pose->data_ptr<float>();
    int64_t* sp = scene->data_ptr<int64_t>();
    const size_t per = static_cast<size_t>(image.channels) * S * S;
    for (int64_t k = 0; k < n; ++k) {
      const RelocSample& s = samples[index[k]];
      std::copy(s.image.begin(), s.image.end(), xp + k * per);
      const auto [cx, cy] = Centre(s.scene);
      const double scale = Scale(s.scene);
      pp[4 * k] = static_cast<float>((s.x - cx) / scale);
      pp[4 * k + 1] = static_cast<float>((s.y - cy) / scale);
      pp[4 * k + 2] = std::cos(s.theta);
      pp[4 * k + 3] = std::sin(s.theta);
      sp[k] = s.scene;
    }
    return x;
  }
};

RelocationNet::RelocationNet(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RelocationNet::RelocationNet(const LaserImageOptions& image, std::vector<SceneBounds> scenes, uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (!ValidLaserImageChannels(image.channels)) {
    throw InputError("<relocation net>", 0, "channels: expected 3, 6, 12 or 18");
  }
  if (scenes.empty()) throw InputError("<relocation net>", 0, "expected at least one scene");
  torch::manual_seed(seed);
  impl_->image = image;
  impl_->scenes = std::move(scenes);
  impl_->net = std::make_shared<Net>(image.channels, image.size_px, static_cast<int>(impl_->scenes.size()));
}

RelocationNet::~RelocationNet() = default;
RelocationNet::RelocationNet(RelocationNet&&) noexcept = default;
RelocationNet& RelocationNet::operator=(RelocationNet&&) noexcept = default;

const LaserImageOptions& RelocationNet::image_options() const { return impl_->image; }
const std::vector<SceneBounds>& RelocationNet::scenes() const { return impl_->scenes; }

int64_t RelocationNet::parameter_count() const {
  int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

void SetTorchThreads(int threads) { torch::set_num_threads(std::max(1, threads)); }

void RelocationNet::Save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  impl_->net->save(archive);
  archive.write("semloc_format", c10::IValue(std::string(kFormat)));
  archive.write("channels", c10::IValue(static_cast<int64_t>(impl_->image.channels)));
  archive.write("size_px", c10::IValue(static_cast<int64_t>(impl_->image.size_px)));
  archive.write("m_per_px", c10::IValue(impl_->image.m_per_px));
  archive.write("canonical", c10::IValue(impl_->image.canonical));
  std::string names;
  torch::Tensor bounds = torch::empty({static_cast<int64_t>(impl_->scenes.size()), 4}, torch::kDouble);
  for (size_t s = 0; s < impl_->scenes.size(); ++s) {
    const SceneBounds& b = impl_->scenes[s];
    names += (s ? "\n" : "") + b.name;
    bounds[s][0] = b.x_min, bounds[s][1] = b.x_max, bounds[s][2] = b.y_min, bounds[s][3] = b.y_max;
  }
  archive.write("scene_names", c10::IValue(names));
  archive.write("scene_bounds", bounds, /*is_buffer=*/true);
  const std::string tmp = path + ".tmp";
  try {
    archive.save_to(tmp);
  } catch (const c10::Error& e) {
    throw InputError(path, 0, std::string("cannot write the model: ") + e.what_without_backtrace());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path, 0, "cannot write the model: " + ec.message());
}

RelocationNet RelocationNet::Load(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "no such model file");
  auto impl = std::make_unique<Impl>();
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    c10::IValue format, channels, size_px, m_per_px, names;
    if (!archive.try_read("semloc_format", format) || !format.isString() || format.toStringRef() != kFormat) {
      throw InputError(path, 0, std::string("not a semloc relocation model (expected format ") + kFormat + ")");
    }
    archive.read("channels", channels);
    archive.read("size_px", size_px);
    archive.read("m_per_px", m_per_px);
    c10::IValue canonical;
    if (archive.try_read("canonical", canonical)) impl->image.canonical = canonical.toBool();
    archive.read("scene_names", names);
    torch::Tensor bounds;
    archive.read("scene_bounds", bounds, /*is_buffer=*/true);
    impl->image.channels = static_cast<int>(channels.toInt());
    impl->image.size_px = static_cast<int>(size_px.toInt());
    impl->image.m_per_px = m_per_px.toDouble();
    if (!ValidLaserImageChannels(impl->image.channels) || impl->image.size_px < 8) {
      throw InputError(path, 0, "model metadata: bad channels or image size");
    }
    std::stringstream ss(names.toStringRef());
    for (std::string name; std::getline(ss, name);) impl->scenes.push_back({name});
    if (impl->scenes.empty() || bounds.size(0) != static_cast<int64_t>(impl->scenes.size()) || bounds.size(1) != 4) {
      throw InputError(path, 0, "model metadata: scene names and bounds disagree");
    }
    auto b = bounds.accessor<double, 2>();
    for (size_t s = 0; s < impl->scenes.size(); ++s) {
      impl->scenes[s].x_min = b[s][0], impl->scenes[s].x_max = b[s][1];
      impl->scenes[s].y_min = b[s][2], impl->scenes[s].y_max = b[s][3];
    }
    impl->net = std::make_shared<Net>(impl->image.channels, impl->image.size_px, static_cast<int>(impl->scenes.size()));
    impl->net->load(archive);
  } catch (const c10::Error& e) {
    throw InputError(path, 0, std::string("truncated or damaged model file: ") + e.what_without_backtrace());
  }
  impl->net->eval();
  return RelocationNet(std::move(impl));
}

std::vector<RelocEpoch> RelocationNet::Train(std::vector<RelocSample> train,
                                             const std::vector<RelocSample>& validation,
                                             const RelocTrainOptions& o,
                                             const std::function<void(int, int, int, double)>& progress,
                                             const std::function<void(int, std::vector<RelocSample>*)>& refresh) {
  SetTorchThreads(o.threads);
  torch::manual_seed(o.seed);
  Net& net = *impl_->net;
  torch::optim::Adam optimizer(net.parameters(), torch::optim::AdamOptions(o.learning_rate));
  auto loss_of = [&](const torch::Tensor& out, const torch::Tensor& scene_logits, const torch::Tensor& pose,
                     const torch::Tensor& scene) {
    using torch::indexing::Slice;
    const torch::Tensor position = (out.index({Slice(), Slice(0, 2)}) - pose.index({Slice(), Slice(0, 2)}))
                                       .pow(2).sum(1).mean();
    const torch::Tensor orientation = (out.index({Slice(), Slice(2, 4)}) - pose.index({Slice(), Slice(2, 4)}))
                                          .pow(2).sum(1).mean();
    torch::Tensor loss = position + o.beta * orientation;
    if (impl_->scenes.size() > 1) loss = loss + o.gamma * torch::nn::functional::cross_entropy(scene_logits, scene);
    return loss;
  };
  std::vector<RelocEpoch> history;
  const int64_t n = static_cast<int64_t>(train.size());
  const int batches = static_cast<int>((n + o.batch_size - 1) / o.batch_size);
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    net.train();
    const torch::Tensor perm = torch::randperm(n, torch::kLong);
    const int64_t* pp = perm.data_ptr<int64_t>();
    double running = 0;
    for (int b = 0; b < batches; ++b) {
      std::vector<int64_t> index(pp + static_cast<int64_t>(b) * o.batch_size,
                                 pp + std::min<int64_t>(n, static_cast<int64_t>(b + 1) * o.batch_size));
      torch::Tensor pose, scene;
      const torch::Tensor x = impl_->Batch(train, index, &pose, &scene);
      optimizer.zero_grad();
      const auto [out, logits] = net.forward(x);
      torch::Tensor loss = loss_of(out, logits, pose, scene);
      loss.backward();
      optimizer.step();
      running += loss.item<double>();
      if (progress) progress(epoch, b + 1, batches, running / (b + 1));
    }
    RelocEpoch e;
    e.epoch = epoch;
    e.train_loss = running / std::max(1, batches);
    if (!validation.empty()) {
      torch::NoGradGuard no_grad;
      net.eval();
      double vloss = 0, perr = 0;
      for (size_t b0 = 0; b0 < validation.size(); b0 += 256) {
        std::vector<int64_t> index;
        for (size_t k = b0; k < std::min(validation.size(), b0 + 256); ++k) index.push_back(static_cast<int64_t>(k));
        torch::Tensor pose, scene;
        const torch::Tensor x = impl_->Batch(validation, index, &pose, &scene);
        const auto [out, logits] = net.forward(x);
        vloss += loss_of(out, logits, pose, scene).item<double>() * index.size();
        auto po = out.accessor<float, 2>();
        auto pt = pose.accessor<float, 2>();
        for (size_t k = 0; k < index.size(); ++k) {
          const double scale = impl_->Scale(validation[index[k]].scene);
          perr += scale * std::hypot(po[k][0] - pt[k][0], po[k][1] - pt[k][1]);
        }
      }
      e.validation_loss = vloss / validation.size();
      e.validation_position_error_m = perr / validation.size();
    }
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    history.push_back(e);
    if (refresh && epoch < o.epochs) {
      refresh(epoch, &train);
      if (static_cast<int64_t>(train.size()) != n) throw std::invalid_argument("RelocationNet::Train: refresh changed the sample count");
    }
  }
  net.eval();
  return history;
}

RelocPrediction RelocationNet::Predict(const std::vector<float>& image, double rotation) const {
  const int S = impl_->image.size_px;
  if (image.size() != static_cast<size_t>(impl_->image.channels) * S * S) {
    throw InputError("<relocation net>", 0, "input image has the wrong size for this model");
  }
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor x =
      torch::from_blob(const_cast<float*>(image.data()), {1, impl_->image.channels, S, S}, torch::kFloat);
  const auto [out, logits] = impl_->net->forward(x);
  const torch::Tensor prob = torch::softmax(logits, 1);
  RelocPrediction p;
  p.scene = static_cast<int>(prob.argmax(1).item<int64_t>());
  p.scene_probability = prob[0][p.scene].item<double>();
  auto o = out.accessor<float, 2>();
  const auto [cx, cy] = impl_->Centre(p.scene);
  const double scale = impl_->Scale(p.scene);
  p.x = cx + scale * o[0][0];
  p.y = cy + scale * o[0][1];
  p.theta = std::remainder(std::atan2(o[0][3], o[0][2]) - rotation, 2 * M_PI);
  return p;
}

}  // namespace semloc
