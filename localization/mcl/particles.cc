#include "localization/mcl/particles.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "core/angles.h"

namespace semloc {

PoseHypothesis ApplyOdometry(const PoseHypothesis& h, const OdomSample& from, const OdomSample& to) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  const double c = std::cos(from.theta), s = std::sin(from.theta);
  const double fx = c * dx + s * dy, fy = -s * dx + c * dy;  // in from's frame
  const double ch = std::cos(h.theta), sh = std::sin(h.theta);
  return {h.x + ch * fx - sh * fy, h.y + sh * fx + ch * fy, WrapAngle(h.theta + to.theta - from.theta), h.weight};
}

void SampleOdometryMotion(const OdomSample& a, const OdomSample& b, const OdometryNoise& o, Rng* rng,
                          std::vector<double>* x, std::vector<double>* y, std::vector<double>* theta, int threads) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double trans = std::hypot(dx, dy);
  const double rot1 = trans > 1e-6 ? AngleDiff(std::atan2(dy, dx), a.theta) : 0.0;
  const double rot2 = AngleDiff(AngleDiff(b.theta, a.theta), rot1);
  const double s_r1 = std::sqrt(o.alpha1 * rot1 * rot1 + o.alpha2 * trans * trans);
  const double s_tr = std::sqrt(o.alpha3 * trans * trans + o.alpha4 * (rot1 * rot1 + rot2 * rot2));
  const double s_r2 = std::sqrt(o.alpha1 * rot2 * rot2 + o.alpha2 * trans * trans);
  // Per particle three draws, r1's, tr's and r2's, in that order.
  ParallelBlocksWithNormals(static_cast<int>(x->size()), 3, rng, threads, [&](int begin, int end, const double* z) {
    for (int i = begin; i < end; ++i) {
      const double r1 = rot1 - s_r1 * z[3 * i], tr = trans - s_tr * z[3 * i + 1], r2 = rot2 - s_r2 * z[3 * i + 2];
      // The heading read once: the compiler cannot tell that x does not alias theta, and
      // reading it again after the store to x kept cos and sin from becoming one sincos.
      const double th = (*theta)[i], heading = th + r1;
      (*x)[i] += tr * std::cos(heading);
      (*y)[i] += tr * std::sin(heading);
      (*theta)[i] = WrapAngle(th + r1 + r2);
    }
  });
}

namespace {

// A process-wide pool of worker threads kept between calls: starting threads per update
// costs ~30 us each, a tenth of a 10 000-particle update. One caller at a time uses it;
// a concurrent caller (sweep cells run pipelines in parallel) runs its blocks inline,
// which gives the same results.
class WorkerPool {
 public:
  static WorkerPool& Get() {
    static WorkerPool pool;
    return pool;
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
  }
  // Runs body over `parts` blocks of [0, n); false when another caller holds the pool.
  bool Run(int n, int parts, const std::function<void(int, int)>& body) {
    std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
    if (!busy) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (static_cast<int>(workers_.size()) < parts - 1) workers_.emplace_back([this] { Work(); });
      body_ = &body, n_ = n, parts_ = parts, next_ = 1;
      remaining_.store(parts - 1);
      generation_.fetch_add(1);
    }
    wake_.notify_all();
    body(0, static_cast<int>(int64_t{n} / parts));  // block 0 on the calling thread
    SpinWhile([&] { return remaining_.load() != 0; });
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return remaining_.load() == 0; });
    body_ = nullptr;
    return true;
  }

 private:
  // Waits up to 100 us while cond() holds: an update's parallel sections follow each
  // other within microseconds, and a sleeping thread takes tens of them to wake.
  template <class Cond>
  static void SpinWhile(Cond cond) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(100);
    while (cond() && std::chrono::steady_clock::now() < until) std::this_thread::yield();
  }

  void Work() {
    uint64_t seen = 0;
    for (;;) {
      SpinWhile([&] { return generation_.load() == seen; });
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || generation_.load() != seen; });
      if (stop_) return;
      seen = generation_.load();
      while (body_ && next_ < parts_) {
        const int part = next_++;
        const auto* body = body_;
        const int n = n_, parts = parts_;
        lock.unlock();
        (*body)(static_cast<int>(int64_t{n} * part / parts), static_cast<int>(int64_t{n} * (part + 1) / parts));
        lock.lock();
        if (remaining_.fetch_sub(1) == 1) done_.notify_one();
      }
    }
  }

  std::mutex busy_, mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(int, int)>* body_ = nullptr;
  int n_ = 0, parts_ = 0, next_ = 0;
  std::atomic<int> remaining_{0};
  std::atomic<uint64_t> generation_{0};
  bool stop_ = false;
};

}  // namespace

void ParallelBlocks(int n, int threads, const std::function<void(int, int)>& body) {
  threads = std::max(1, std::min(threads, n / 256));  // a block of fewer particles is not worth a thread
  if (threads <= 1 || !WorkerPool::Get().Run(n, threads, body)) body(0, n);
}

void ParallelBlocksWithNormals(int n, int per, Rng* rng, int threads,
                               const std::function<void(int, int, const double*)>& body) {
  // The uniforms come from the one stream in order; their logs and square roots are
  // taken block by block, each block filling its own particles' draws.
  thread_local NormalPlan plan_scratch;
  thread_local std::vector<double> z_scratch;
  // References: in the pool's threads the names would be those threads' own scratch.
  NormalPlan& plan = plan_scratch;
  std::vector<double>& z = z_scratch;
  rng->PlanNormals(per * n, &plan);
  z.resize(static_cast<size_t>(per) * n);
  ParallelBlocks(n, threads, [&](int begin, int end) {
    plan.Fill(z.data(), per * begin, per * end);
    body(begin, end, z.data());
  });
}

double EffectiveSampleSize(const std::vector<double>& w) {
  double s = 0;
  for (double v : w) s += v * v;
  return s > 0 ? 1.0 / s : 0.0;
}

void SystematicResample(const std::vector<double>& w, Rng* rng, std::vector<int>* indices, int count) {
  const int n = static_cast<int>(w.size());
  indices->resize(count);
  const double step = 1.0 / count;
  double u = rng->Uniform(0, step), c = w[0];
  int j = 0;
  for (int i = 0; i < count; ++i, u += step) {
    while (u > c && j < n - 1) c += w[++j];
    (*indices)[i] = j;
  }
}

bool NormalizeFromLog(const std::vector<double>& log_w, std::vector<double>* w, int threads) {
  const size_t n = log_w.size();
  w->resize(n);
  double max_lw = -INFINITY;
  for (double l : log_w) max_lw = std::max(max_lw, l);
  double total = 0;
  if (std::isfinite(max_lw)) {
    ParallelBlocks(static_cast<int>(n), threads, [&](int begin, int end) {
      for (int i = begin; i < end; ++i) (*w)[i] = std::exp(log_w[i] - max_lw);
    });
    for (size_t i = 0; i < n; ++i) total += (*w)[i];  // in order: the same for any thread count
  }
  if (!(total > 0) || !std::isfinite(total)) {
    std::fill(w->begin(), w->end(), 1.0 / n);
    return false;
  }
  for (double& v : *w) v /= total;
  return true;
}

void AugmentedMcl::Observe(double mean_likelihood) {
  if (!enabled()) return;
  if (w_slow_ == 0) w_slow_ = w_fast_ = mean_likelihood;
  w_slow_ += alpha_slow_ * (mean_likelihood - w_slow_);
  w_fast_ += alpha_fast_ * (mean_likelihood - w_fast_);
}

double AugmentedMcl::InjectionProbability() const {
  return enabled() && w_slow_ > 0 ? std::max(0.0, 1.0 - w_fast_ / w_slow_) : 0.0;
}

double PositionSpread(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& w) {
  double sx = 0, sy = 0;
  for (size_t i = 0; i < x.size(); ++i) sx += w[i] * x[i], sy += w[i] * y[i];
  double var = 0;
  for (size_t i = 0; i < x.size(); ++i) var += w[i] * ((x[i] - sx) * (x[i] - sx) + (y[i] - sy) * (y[i] - sy));
  return std::sqrt(var);
}

}  // namespace semloc
