// libsemloc_torch.so: Relocation-Net in libtorch, the module RelocationNet loads
// (torch_module.h says why it is a module). The only file of semloc that includes torch.
#include "localization/reloc/torch_module.h"

#include <torch/torch.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/error.h"

namespace semloc {
namespace {

constexpr const char* kFormat = "semloc-relocation-net-1";

constexpr int kModeOutputs = 5;  // logit, x, y, cos, sin
// Relaxed winner-takes-all: the share of the loss spread over the modes that did not win.
constexpr double kLoserShare = 0.05;

struct Net : torch::nn::Module {
  Net(int channels, int size_px, int scenes, int modes) {
    const int widths[5] = {64, 128, 192, 128, 64};
    const int kernels[5] = {7, 5, 5, 3, 3};
    int in = channels, size = size_px;
    for (int i = 0; i < 5; ++i) {
      conv.push_back(register_module(
          "conv" + std::to_string(i + 1),
          torch::nn::Conv2d(
              torch::nn::Conv2dOptions(in, widths[i], kernels[i]).stride(2).padding(kernels[i] / 2).bias(false))));
      norm.push_back(register_module("norm" + std::to_string(i + 1), torch::nn::BatchNorm2d(widths[i])));
      in = widths[i];
      size = (size + 1) / 2;
    }
    const int flat = in * size * size;
    fc1 = register_module("fc1", torch::nn::Linear(flat, 256));
    fc2 = register_module("fc2", torch::nn::Linear(256, 128));
    fc3 = register_module("fc3", torch::nn::Linear(128, 64));
    pose = register_module("pose", torch::nn::Linear(64, modes == 1 ? 4 : modes * kModeOutputs));
    scene = register_module("scene", torch::nn::Linear(64, std::max(1, scenes)));
    if (modes > 1) {
      // Modes that start alike win alike: the biases spread their positions over the scene.
      torch::NoGradGuard no_grad;
      const torch::Tensor b = pose->bias.view({modes, kModeOutputs});
      b.select(1, 1).uniform_(-0.8, 0.8);
      b.select(1, 2).uniform_(-0.8, 0.8);
    }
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

// The K-mode head's output [B, K * 5] as per-mode tensors.
struct Modes {
  torch::Tensor logits;     // [B, K]: which mode is nearest the truth
  torch::Tensor position;   // [B, K, 2]
  torch::Tensor direction;  // [B, K, 2] (cos, sin), not normalised, as the regressor's
};

Modes SplitModes(const torch::Tensor& out, int modes) {
  using torch::indexing::Slice;
  const torch::Tensor o = out.view({-1, modes, kModeOutputs});
  return {o.select(2, 0), o.index({Slice(), Slice(), Slice(1, 3)}), o.index({Slice(), Slice(), Slice(3, 5)})};
}

// Multiple-hypothesis prediction (Rupprecht et al., ICCV 2017): each mode's error is the
// seed's loss, position + beta * orientation; the mode nearest the truth (the winner)
// takes 1 - kLoserShare of the loss and the others share the rest (so none is left
// behind), and the logits learn by cross-entropy which mode wins -- the weights the
// filter is seeded with.
torch::Tensor ModesLoss(const Modes& m, const torch::Tensor& pose, double beta, double gamma) {
  using torch::indexing::Slice;
  const torch::Tensor p = pose.index({Slice(), Slice(0, 2)}).unsqueeze(1);
  const torch::Tensor u = pose.index({Slice(), Slice(2, 4)}).unsqueeze(1);
  const torch::Tensor error = (p - m.position).pow(2).sum(2) + beta * (u - m.direction).pow(2).sum(2);  // [B, K]
  const torch::Tensor winner = error.argmin(1);
  const int64_t k = error.size(1);
  const torch::Tensor share =
      torch::full_like(error, kLoserShare / (k - 1)).scatter_(1, winner.unsqueeze(1), 1 - kLoserShare);
  return (share * error).sum(1).mean() + gamma * torch::nn::functional::cross_entropy(m.logits, winner);
}

// CRC-32 (zlib) of every parameter's and buffer's name and bytes, in the module's order:
// written with a model and compared when it is loaded, so that damaged parameters are
// an error rather than a network that answers garbage.
int64_t ContentChecksum(Net& net) {
  uLong crc = crc32(0L, Z_NULL, 0);
  auto add = [&](const std::string& name, const torch::Tensor& t) {
    crc = crc32(crc, reinterpret_cast<const Bytef*>(name.data()), static_cast<uInt>(name.size()));
    const torch::Tensor c = t.detach().contiguous().cpu();
    crc = crc32(crc, static_cast<const Bytef*>(c.data_ptr()), static_cast<uInt>(c.nbytes()));
  };
  for (const auto& p : net.named_parameters(true)) add(p.key(), p.value());
  for (const auto& b : net.named_buffers(true)) add(b.key(), b.value());
  return static_cast<int64_t>(crc);
}

class TorchNet final : public RelocationBackend {
 public:
  std::shared_ptr<Net> net_;

  void Save(const std::string& path) const override {
    torch::serialize::OutputArchive archive;
    net_->save(archive);
    archive.write("semloc_format", c10::IValue(std::string(kFormat)));
    archive.write("channels", c10::IValue(static_cast<int64_t>(image.channels)));
    archive.write("size_px", c10::IValue(static_cast<int64_t>(image.size_px)));
    archive.write("m_per_px", c10::IValue(image.m_per_px));
    archive.write("canonical", c10::IValue(image.canonical));
    archive.write("modes", c10::IValue(static_cast<int64_t>(modes)));
    std::string names;
    torch::Tensor bounds = torch::empty({static_cast<int64_t>(scenes.size()), 4}, torch::kDouble);
    for (size_t s = 0; s < scenes.size(); ++s) {
      const SceneBounds& b = scenes[s];
      names += (s ? "\n" : "") + b.name;
      bounds[s][0] = b.x_min, bounds[s][1] = b.x_max, bounds[s][2] = b.y_min, bounds[s][3] = b.y_max;
    }
    archive.write("scene_names", c10::IValue(names));
    archive.write("scene_bounds", bounds, /*is_buffer=*/true);
    archive.write("content_crc32", c10::IValue(ContentChecksum(*net_)));
    // path is a fresh temporary of the caller's (RelocationNet::Save), renamed into place
    // there: any failure here is the caller's to clean up.
    try {
      archive.save_to(path);
    } catch (const std::exception& e) {
      const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
      throw InputError(path, 0, std::string("write failed: ") + (c10_error ? c10_error->what_without_backtrace() : e.what()));
    }
  }

  std::vector<RelocEpoch> Train(std::vector<RelocSample> train, const std::vector<RelocSample>& validation,
                                const RelocTrainOptions& o, const std::function<void(int, int, int, double)>& progress,
                                const std::function<void(int, std::vector<RelocSample>*)>& refresh) override {
    SetThreads(o.threads);
    torch::manual_seed(o.seed);
    Net& net = *net_;
    torch::optim::Adam optimizer(net.parameters(), torch::optim::AdamOptions(o.learning_rate));
    auto loss_of = [&](const torch::Tensor& out, const torch::Tensor& scene_logits, const torch::Tensor& pose,
                       const torch::Tensor& scene) {
      using torch::indexing::Slice;
      if (modes > 1) {
        torch::Tensor loss = ModesLoss(SplitModes(out, modes), pose, o.beta, o.gamma);
        if (scenes.size() > 1) loss = loss + o.gamma * torch::nn::functional::cross_entropy(scene_logits, scene);
        return loss;
      }
      const torch::Tensor position =
          (out.index({Slice(), Slice(0, 2)}) - pose.index({Slice(), Slice(0, 2)})).pow(2).sum(1).mean();
      const torch::Tensor orientation =
          (out.index({Slice(), Slice(2, 4)}) - pose.index({Slice(), Slice(2, 4)})).pow(2).sum(1).mean();
      torch::Tensor loss = position + o.beta * orientation;
      if (scenes.size() > 1) loss = loss + o.gamma * torch::nn::functional::cross_entropy(scene_logits, scene);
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
        const torch::Tensor x = Batch(train, index, &pose, &scene);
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
          const torch::Tensor x = Batch(validation, index, &pose, &scene);
          const auto [out, logits] = net.forward(x);
          vloss += loss_of(out, logits, pose, scene).item<double>() * index.size();
          const torch::Tensor strongest = StrongestPosition(out).contiguous();
          auto po = strongest.accessor<float, 2>();
          auto pt = pose.accessor<float, 2>();
          for (size_t k = 0; k < index.size(); ++k) {
            const double scale = Scale(validation[index[k]].scene);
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
        if (static_cast<int64_t>(train.size()) != n)
          throw std::invalid_argument("RelocationNet::Train: refresh changed the sample count");
      }
    }
    net.eval();
    return history;
  }

  RelocPrediction Predict(const std::vector<float>& pixels, double rotation) const override {
    const int S = image.size_px;
    // The net is in eval mode outside Train() (constructor, Load, Train's end): Predict
    // changes nothing and may run on several threads at once (semloc reloc eval -j).
    torch::NoGradGuard no_grad;
    const torch::Tensor x =
        torch::from_blob(const_cast<float*>(pixels.data()), {1, image.channels, S, S}, torch::kFloat);
    const auto [out, logits] = net_->forward(x);
    const torch::Tensor prob = torch::softmax(logits, 1);
    RelocPrediction p;
    p.scene = static_cast<int>(prob.argmax(1).item<int64_t>());
    for (int64_t k = 0; k < prob.size(1); ++k) p.scene_probabilities.push_back(prob[0][k].item<double>());
    const auto [cx, cy] = Centre(p.scene);
    const double scale = Scale(p.scene);
    if (modes == 1) {
      auto o = out.accessor<float, 2>();
      p.modes.push_back({cx + scale * o[0][0], cy + scale * o[0][1],
                         std::remainder(std::atan2(o[0][3], o[0][2]) - rotation, 2 * M_PI), 1.0});
    } else {
      const Modes m = SplitModes(out, modes);
      const torch::Tensor w = torch::softmax(m.logits[0], 0).contiguous(), pos = m.position[0].contiguous(),
                          dir = m.direction[0].contiguous();
      auto wa = w.accessor<float, 1>();
      auto pa = pos.accessor<float, 2>();
      auto da = dir.accessor<float, 2>();
      for (int k = 0; k < modes; ++k) {
        p.modes.push_back({cx + scale * pa[k][0], cy + scale * pa[k][1],
                           std::remainder(std::atan2(da[k][1], da[k][0]) - rotation, 2 * M_PI), wa[k]});
      }
      // Strongest first; ties keep the head's order (stable).
      std::stable_sort(p.modes.begin(), p.modes.end(),
                       [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.weight > b.weight; });
    }
    p.x = p.modes[0].x;
    p.y = p.modes[0].y;
    p.theta = p.modes[0].theta;
    return p;
  }

  int64_t parameter_count() const override {
    int64_t n = 0;
    for (const auto& p : net_->parameters()) n += p.numel();
    return n;
  }

  static void SetThreads(int threads) { torch::set_num_threads(std::max(1, threads)); }

 private:
  // Normalised (x, y) of each sample's strongest mode, [B, 2].
  torch::Tensor StrongestPosition(const torch::Tensor& out) const {
    using torch::indexing::Slice;
    if (modes == 1) return out.index({Slice(), Slice(0, 2)});
    const Modes m = SplitModes(out, modes);
    const torch::Tensor best = m.logits.argmax(1).view({-1, 1, 1}).expand({-1, 1, 2});
    return m.position.gather(1, best).squeeze(1);
  }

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

std::unique_ptr<RelocationBackend> Create(const LaserImageOptions& image, std::vector<SceneBounds> scenes,
                                          uint64_t seed, int modes) {
  torch::manual_seed(seed);
  auto net = std::make_unique<TorchNet>();
  net->image = image;
  net->scenes = std::move(scenes);
  net->modes = modes;
  net->net_ = std::make_shared<Net>(image.channels, image.size_px, static_cast<int>(net->scenes.size()), modes);
  net->net_->eval();  // inference mode outside Train(), so that Predict writes nothing
  return net;
}

std::unique_ptr<RelocationBackend> Load(const std::string& path,
                                        void (*check)(const std::string& path, const RelocationBackend& metadata)) {
  auto net = std::make_unique<TorchNet>();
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
    if (archive.try_read("canonical", canonical)) net->image.canonical = canonical.toBool();
    c10::IValue modes;  // absent in the models written before the K-mode head: 1
    if (archive.try_read("modes", modes)) net->modes = static_cast<int>(modes.toInt());
    archive.read("scene_names", names);
    torch::Tensor bounds;
    archive.read("scene_bounds", bounds, /*is_buffer=*/true);
    net->image.channels = static_cast<int>(channels.toInt());
    net->image.size_px = static_cast<int>(size_px.toInt());
    net->image.m_per_px = m_per_px.toDouble();
    std::stringstream ss(names.toStringRef());
    for (std::string name; std::getline(ss, name);) net->scenes.push_back({name});
    if (net->scenes.empty() || bounds.size(0) != static_cast<int64_t>(net->scenes.size()) || bounds.size(1) != 4) {
      throw InputError(path, 0, "model metadata: scene names and bounds disagree");
    }
    auto b = bounds.accessor<double, 2>();
    for (size_t s = 0; s < net->scenes.size(); ++s) {
      net->scenes[s].x_min = b[s][0], net->scenes[s].x_max = b[s][1];
      net->scenes[s].y_min = b[s][2], net->scenes[s].y_max = b[s][3];
    }
    check(path, *net);
    net->net_ = std::make_shared<Net>(net->image.channels, net->image.size_px, static_cast<int>(net->scenes.size()),
                                      net->modes);
    net->net_->load(archive);
    c10::IValue crc;  // absent in the models written before checksums: loaded unverified
    if (archive.try_read("content_crc32", crc)) {
      if (crc.toInt() != ContentChecksum(*net->net_)) {
        throw InputError(path, 0,
                         "damaged model file: its parameters do not match the checksum written with them "
                         "(content_crc32); train it again");
      }
      net->checksum_verified = true;
    }
    for (const auto& p : net->net_->named_parameters(true))
      if (!torch::isfinite(p.value()).all().item<bool>()) {
        throw InputError(path, 0, "damaged model file: parameter " + p.key() + " holds NaN or Inf");
      }
  } catch (const InputError&) {
    throw;
  } catch (const c10::Error& e) {
    throw InputError(path, 0, std::string("truncated or damaged model file: ") + e.what_without_backtrace());
  } catch (const std::exception& e) {
    // Not every libtorch failure is a c10::Error: the TorchScript type parser the
    // unpickler calls on a damaged class name throws torch::jit::ErrorReport, a
    // std::exception (tests/fuzz/regressions/model/damaged-type-name).
    throw InputError(path, 0, std::string("truncated or damaged model file: ") + e.what());
  }
  net->net_->eval();
  return net;
}

void SetThreads(int threads) { TorchNet::SetThreads(threads); }

}  // namespace
}  // namespace semloc

extern "C" __attribute__((visibility("default"))) const semloc::TorchModule* semloc_torch_module() {
  static const semloc::TorchModule module{semloc::TorchModule::kAbi, semloc::Create, semloc::Load, semloc::SetThreads};
  return &module;
}
