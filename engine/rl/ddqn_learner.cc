// The only translation unit with torch in it (compile cost: toolchain notes).
#include "rl/ddqn_learner.h"

#include <torch/torch.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/foveated_view.h"
#include "rl/policy_header.h"
#include "rl/policy_library.h"

namespace lakewatch {

namespace {

struct DuelingQNetworkImpl : torch::nn::Module {
  DuelingQNetworkImpl(const QNetworkSpec& spec) {
    if (spec.map_agnostic()) {
      // 25 (or 30) x 15 x 15 -> 32 x 15 x 15 -> 32 x 7 x 7 -> 16 x 5 x 5 (q_network.h).
      using Options = torch::nn::Conv2dOptions;
      const int planes = FoveatedChannels(spec.observation_channels());
      conv1 = register_module("conv1", torch::nn::Conv2d(Options(planes, 32, 3).padding(1)));
      conv2 = register_module("conv2", torch::nn::Conv2d(Options(32, 32, 3).stride(2)));
      conv3 = register_module("conv3", torch::nn::Conv2d(Options(32, 16, 3)));
    } else {
      const int stride = spec.architecture == "paper" ? 1 : 2;
      const int c1 = spec.architecture == "paper" ? 64 : 16;
      auto conv = [&](int in, int out) {
        return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(stride));
      };
      conv1 = register_module("conv1", conv(kObservationChannels, c1));
      conv2 = register_module("conv2", conv(c1, 32));
      conv3 = register_module("conv3", conv(32, 16));
    }
    features = register_module("features", torch::nn::Linear(spec.feature_count(), 1024));
    pre = register_module("pre", torch::nn::Linear(1024, 255));
    fc1 = register_module("fc1", torch::nn::Linear(255 + spec.scalar_count(), 256));
    fc2 = register_module("fc2", torch::nn::Linear(256, 256));
    advantage1 = register_module("advantage1", torch::nn::Linear(256, 64));
    advantage2 = register_module("advantage2", torch::nn::Linear(64, kActionCount));
    value1 = register_module("value1", torch::nn::Linear(256, 64));
    value2 = register_module("value2", torch::nn::Linear(64, 1));
  }

  // x: [B, C, H, W], scalars: [B, 1] the SD (or [B, 2] the SD, the budget left) -> Q: [B, 8]
  torch::Tensor forward(torch::Tensor x, torch::Tensor scalars) {
    x = torch::relu(conv1(x));
    x = torch::relu(conv2(x));
    x = torch::relu(conv3(x));
    x = features(x.flatten(1));       // no activation (docs/implementation-notes.md §8)
    x = torch::relu(pre(x));          // 255 ...
    x = torch::cat({x, scalars}, 1);  // ... + the observer's SD = 256 (+ its budget left)
    x = torch::relu(fc2(torch::relu(fc1(x))));
    const torch::Tensor a = advantage2(torch::relu(advantage1(x)));
    const torch::Tensor v = value2(torch::relu(value1(x)));
    return v + a - a.mean(1, true);  // Eq. 16
  }

  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr}, conv3{nullptr};
  torch::nn::Linear features{nullptr}, pre{nullptr}, fc1{nullptr}, fc2{nullptr};
  torch::nn::Linear advantage1{nullptr}, advantage2{nullptr}, value1{nullptr}, value2{nullptr};
};
TORCH_MODULE(DuelingQNetwork);

// The reference's corrupted o': floor(q * 65535) of the already-quantized
// q = floor(x * 65535), wrapped to uint16: (65536 - q) mod 65536, decoded / 65535.
float Corrupt(float x) {
  const uint32_t q = static_cast<uint32_t>(std::floor(std::clamp(x, 0.0f, 1.0f) * 65535.0f));
  const uint32_t wrapped = (q * 65535u) & 0xFFFFu;
  return static_cast<float>(wrapped / 65535.0);
}

}  // namespace

// OpenBLAS (behind Debian's libtorch, through libblas.so.3) runs its own thread pool;
// two threads on two busy cores were up to 20x slower than one (toolchain notes). It stays
// at one thread whatever torch's count: OpenBLAS's pool beside torch's two threads made a
// batch-128 update 38% slower than one thread, torch's two alone 27-34% faster
// (BM_DdqnUpdate/foveated_2threads).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

void ConfigureTorchForCpu(int threads) {
  if (openblas_set_num_threads) openblas_set_num_threads(1);
  torch::set_num_threads(threads);
}

int TorchThreads() { return torch::get_num_threads(); }

struct DdqnLearner::Impl {
  DuelingQNetwork online{nullptr}, target{nullptr};
  std::unique_ptr<torch::optim::Adam> optimizer;

  bool egocentric = false;
  bool foveated = false;
  int observation_channels = kObservationChannels;

  torch::Tensor Decode(const GridMap& map, const std::vector<const CompactObservation*>& obs,
                       bool corrupt) {
    if (foveated) {
      const int size = FoveatedSize(observation_channels);
      std::vector<float> buffer(obs.size() * size);
      for (size_t i = 0; i < obs.size(); ++i) {
        LW_CHECK(static_cast<int>(obs[i]->view.size()) == size);
        DecompressFoveated(*obs[i], buffer.data() + i * size);
      }
      if (corrupt)
        for (float& v : buffer) v = Corrupt(v);
      return torch::from_blob(
                 buffer.data(),
                 {static_cast<int64_t>(obs.size()), FoveatedChannels(observation_channels),
                  kFoveatedWindow, kFoveatedWindow},
                 torch::kFloat32)
          .clone();
    }
    const int hw = map.size();
    const size_t per = static_cast<size_t>(kObservationChannels) * hw;
    // Local, so that planners on several threads can share one network for inference.
    std::vector<float> buffer(obs.size() * per);
    std::vector<float> full(egocentric ? per : 0);  // the map-fixed view, before the shift
    for (size_t i = 0; i < obs.size(); ++i) {
      float* out = buffer.data() + i * per;
      if (egocentric) {
        Decompress(map, *obs[i], full.data());
        EgocentricView(full.data(), map.rows(), map.cols(), obs[i]->positions.at(0), out);
      } else {
        Decompress(map, *obs[i], out);
      }
      if (corrupt)
        for (size_t k = 0; k < per; ++k) out[k] = Corrupt(out[k]);
    }
    return torch::from_blob(
               buffer.data(),
               {static_cast<int64_t>(obs.size()), kObservationChannels, map.rows(), map.cols()},
               torch::kFloat32)
        .clone();
  }
};

DdqnLearner::DdqnLearner(const LearnerConfig& config, const GridMap& map)
    : config_(config), map_(map), impl_(std::make_unique<Impl>()) {}

DdqnLearner::~DdqnLearner() = default;

Result<std::unique_ptr<DdqnLearner>> DdqnLearner::Create(const LearnerConfig& config,
                                                         const GridMap& map) {
  LearnerConfig c = config;
  c.network.rows = map.rows();
  c.network.cols = map.cols();
  Status st = c.network.Validate();
  if (!st.ok()) return st;
  torch::manual_seed(c.seed);
  std::unique_ptr<DdqnLearner> learner(new DdqnLearner(c, map));
  Impl& impl = *learner->impl_;
  impl.online = DuelingQNetwork(c.network);
  impl.target = DuelingQNetwork(c.network);
  impl.egocentric = c.network.egocentric();
  impl.foveated = c.network.map_agnostic();
  impl.observation_channels = c.network.observation_channels();
  // The target starts as a copy of the online network (Algorithm 1, line 3).
  {
    torch::NoGradGuard no_grad;
    auto src = impl.online->parameters();
    auto dst = impl.target->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  }
  impl.optimizer = std::make_unique<torch::optim::Adam>(impl.online->parameters(),
                                                        torch::optim::AdamOptions(c.learning_rate));
  return learner;
}

CompactObservation DdqnLearner::Encode(const Observation& o) const {
  if (!config_.network.map_agnostic()) return Compress(map_, o);
  LW_CHECK(o.channels == config_.network.observation_channels());
  return CompressFoveated(o);
}

std::vector<QValues> DdqnLearner::Q(const std::vector<const Observation*>& observations) {
  std::vector<CompactObservation> compact;
  compact.reserve(observations.size());
  for (const Observation* o : observations) compact.push_back(Encode(*o));
  std::vector<const CompactObservation*> ptrs;
  for (const CompactObservation& c : compact) ptrs.push_back(&c);
  return Q(ptrs);
}

namespace {
// The dense layers' scalars, [B, spec.scalar_count()]: each observation's SD, then its
// budget left where the network reads it. `sd_of` supplies the SD (o' is fed o's SD).
torch::Tensor Scalars(const QNetworkSpec& spec,
                      const std::vector<const CompactObservation*>& observations,
                      const std::vector<const CompactObservation*>& sd_of) {
  std::vector<float> v;
  for (size_t i = 0; i < observations.size(); ++i) {
    v.push_back(sd_of[i]->sd);
    if (spec.reads_budget()) v.push_back(observations[i]->budget_left);
  }
  return torch::from_blob(v.data(),
                          {static_cast<int64_t>(observations.size()), spec.scalar_count()},
                          torch::kFloat32)
      .clone();
}

// Q values of `net` for compact observations, no gradient.
template <typename Net>
std::vector<QValues> Forward(Net& net, const QNetworkSpec& spec, torch::Tensor x,
                             const std::vector<const CompactObservation*>& observations) {
  torch::NoGradGuard no_grad;
  const torch::Tensor q = net->forward(x, Scalars(spec, observations, observations)).contiguous();
  std::vector<QValues> out(observations.size());
  const float* p = q.data_ptr<float>();
  for (size_t i = 0; i < out.size(); ++i)
    for (int a = 0; a < kActionCount; ++a) out[i][a] = p[i * kActionCount + a];
  return out;
}
}  // namespace

std::vector<QValues> DdqnLearner::Q(const std::vector<const CompactObservation*>& observations) {
  return Forward(impl_->online, config_.network, impl_->Decode(map_, observations, false),
                 observations);
}

std::vector<QValues> DdqnLearner::TargetQ(
    const std::vector<const CompactObservation*>& observations) {
  return Forward(impl_->target, config_.network, impl_->Decode(map_, observations, false),
                 observations);
}

std::vector<double> DdqnLearner::Targets(const std::vector<Transition>& batch) {
  std::vector<double> w(batch.size(), 1.0);
  return Update(batch, w, /*learn=*/false).td_errors;
}

DdqnLearner::UpdateResult DdqnLearner::Update(const std::vector<Transition>& batch,
                                              const std::vector<double>& weights) {
  return Update(batch, weights, /*learn=*/true);
}

DdqnLearner::UpdateResult DdqnLearner::Update(const std::vector<Transition>& batch,
                                              const std::vector<double>& weights, bool learn) {
  LW_CHECK(!batch.empty() && batch.size() == weights.size());
  const int64_t b = static_cast<int64_t>(batch.size());
  std::vector<const CompactObservation*> obs, next;
  std::vector<float> rewards, dones, w;
  std::vector<int64_t> actions;
  for (size_t i = 0; i < batch.size(); ++i) {
    obs.push_back(&batch[i].observation);
    // The corrupted variant builds o' from o, as the reference's bug does.
    next.push_back(config_.next_state == NextStateStorage::kCorrupted ? &batch[i].observation
                                                                      : &batch[i].next_observation);
    rewards.push_back(batch[i].reward);
    dones.push_back(batch[i].done ? 1.0f : 0.0f);
    actions.push_back(batch[i].action);
    w.push_back(static_cast<float>(weights[i]));
  }
  const torch::Tensor x = impl_->Decode(map_, obs, false);
  const torch::Tensor x_next =
      impl_->Decode(map_, next, config_.next_state == NextStateStorage::kCorrupted);
  auto tensor = [b](std::vector<float>& v) {
    return torch::from_blob(v.data(), {b}, torch::kFloat32).clone();
  };
  const torch::Tensor scalars = Scalars(config_.network, obs, obs);
  // The same SD is fed for o and o' (as the reference does); o' has its own budget left.
  const torch::Tensor scalars_next = Scalars(config_.network, next, obs);
  const torch::Tensor r = tensor(rewards), done = tensor(dones), iw = tensor(w);
  const torch::Tensor a = torch::from_blob(actions.data(), {b, 1}, torch::kInt64).clone();

  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    const double discount = std::pow(config_.gamma, config_.n_step);
    const torch::Tensor scaled = static_cast<float>(config_.reward_scale) * r;
    if (config_.bootstrap == Bootstrap::kMunchausen) {
      const double t = config_.munchausen_temperature;
      const torch::Tensor q_next = impl_->target->forward(x_next, scalars_next);
      const torch::Tensor log_pi_next = torch::log_softmax(q_next / t, 1);
      const torch::Tensor soft_value = (log_pi_next.exp() * (q_next - t * log_pi_next)).sum(1);
      const torch::Tensor log_pi =
          torch::log_softmax(impl_->target->forward(x, scalars) / t, 1).gather(1, a).squeeze(1);
      const torch::Tensor bonus =
          config_.munchausen_alpha * torch::clamp(t * log_pi, config_.munchausen_clip, 0.0);
      y = scaled + bonus + discount * (1.0f - done) * soft_value;
    } else {
      const torch::Tensor best = impl_->online->forward(x_next, scalars_next).argmax(1, true);
      const torch::Tensor q_next =
          impl_->target->forward(x_next, scalars_next).gather(1, best).squeeze(1);
      y = scaled + discount * (1.0f - done) * q_next;
    }
  }
  if (!learn) {
    // Targets only: return y itself in td_errors.
    UpdateResult out;
    const torch::Tensor y_c = y.contiguous();
    out.td_errors.assign(y_c.data_ptr<float>(), y_c.data_ptr<float>() + b);
    return out;
  }
  const torch::Tensor q = impl_->online->forward(x, scalars).gather(1, a).squeeze(1);
  const torch::Tensor td = y - q;
  const torch::Tensor loss = (iw * td.pow(2)).mean();
  impl_->optimizer->zero_grad();
  loss.backward();
  impl_->optimizer->step();
  if (config_.target_update == TargetUpdate::kPolyak) {
    torch::NoGradGuard no_grad;
    auto src = impl_->online->parameters();
    auto dst = impl_->target->parameters();
    for (size_t i = 0; i < src.size(); ++i)
      dst[i].mul_(1.0 - config_.tau).add_(src[i], config_.tau);
  }
  UpdateResult out;
  out.loss = loss.item<double>();
  const torch::Tensor td_c = td.detach().contiguous();
  const float* p = td_c.data_ptr<float>();
  out.td_errors.assign(p, p + b);
  return out;
}

Result<std::unique_ptr<DdqnLearner>> DdqnLearner::FromPolicyFile(const std::string& path,
                                                                 const GridMap& map) {
  Result<PolicyHeader> header = ReadPolicyHeader(path);
  if (!header.ok()) return header.status();
  Status fits = PolicyFitsMap(header.value(), path, map);
  if (!fits.ok()) return fits;
  LearnerConfig config;
  config.network.architecture = header.value().architecture;
  Result<std::unique_ptr<DdqnLearner>> learner = Create(config, map);
  if (!learner.ok()) return Status::InvalidArgument(path + ": " + learner.message());
  LW_RETURN_IF_ERROR(learner.value()->Load(path));
  LW_ASSIGN_OR_RETURN(const TrainedSettings trained, ReadTrainedSettings(path));
  learner.value()->trained_channel_ = trained.channel;
  learner.value()->trained_views_ = trained.grid_views;
  if (learner.value()->trained_views_ == 8 && !header.value().map_agnostic)
    return Status::InvalidArgument(path +
                                   ": its training config says 8 views of the grid, which a "
                                   "network of fixed map size cannot read");
  return learner;
}

std::vector<float> DdqnLearner::FlatParameters() const {
  std::vector<float> flat;
  flat.reserve(static_cast<size_t>(parameter_count()));
  for (const torch::Tensor& p : impl_->online->parameters()) {
    const torch::Tensor c = p.detach().contiguous();
    flat.insert(flat.end(), c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  }
  return flat;
}

void DdqnLearner::SetFlatParameters(const std::vector<float>& flat) {
  LW_CHECK(static_cast<int64_t>(flat.size()) == parameter_count());
  torch::NoGradGuard no_grad;
  size_t at = 0;
  auto online = impl_->online->parameters();
  auto target = impl_->target->parameters();
  for (size_t i = 0; i < online.size(); ++i) {
    const int64_t n = online[i].numel();
    const torch::Tensor v =
        torch::from_blob(const_cast<float*>(flat.data() + at), online[i].sizes(), torch::kFloat32);
    online[i].copy_(v);
    target[i].copy_(v);
    at += static_cast<size_t>(n);
  }
}

std::vector<double> DdqnLearner::TdErrors(const std::vector<Transition>& batch) {
  const std::vector<double> y = Targets(batch);
  std::vector<const CompactObservation*> obs;
  for (const Transition& t : batch) obs.push_back(&t.observation);
  const std::vector<QValues> q = Q(obs);
  std::vector<double> td(batch.size());
  for (size_t i = 0; i < batch.size(); ++i) td[i] = y[i] - q[i][batch[i].action];
  return td;
}

int64_t DdqnLearner::parameter_count() const {
  int64_t n = 0;
  for (const torch::Tensor& p : impl_->online->parameters()) n += p.numel();
  return n;
}

Status DdqnLearner::Save(const std::string& path, bool training_state) const {
  std::ostringstream blob;
  if (!training_state) {
    torch::serialize::OutputArchive archive;
    impl_->online->save(archive);
    archive.save_to(blob);
  } else {
    torch::serialize::OutputArchive archive;
    impl_->online->save(archive);
    torch::serialize::OutputArchive target;
    impl_->target->save(target);
    archive.write("target", target);
    torch::serialize::OutputArchive optimizer;
    impl_->optimizer->save(optimizer);
    archive.write("optimizer", optimizer);
    archive.save_to(blob);
  }
  return WriteFileAtomically(
      path, PolicyHeaderLine(config_.network, parameter_count()) + "\n" + blob.str());
}

Status DdqnLearner::InitFrom(const std::string& path) {
  LW_ASSIGN_OR_RETURN(const PolicyHeader header, ReadPolicyHeader(path));
  if (!Widens(header, config_.network)) return Load(path);
  LearnerConfig narrow_config = config_;
  narrow_config.network.architecture = "foveated";
  LW_ASSIGN_OR_RETURN(std::unique_ptr<DdqnLearner> narrow, Create(narrow_config, map_));
  LW_RETURN_IF_ERROR(narrow->Load(path));
  torch::NoGradGuard no_grad;
  auto from = narrow->impl_->online->named_parameters();
  for (auto* net : {&impl_->online, &impl_->target})
    for (auto& to : (*net)->named_parameters()) {
      const torch::Tensor& source = from[to.key()];
      if (to.key() != "conv1.weight") {
        to.value().copy_(source);
        continue;
      }
      // [32, 5 levels x 5, 3, 3] -> [32, 5 levels x 6, 3, 3]: level l's channel c moves from
      // plane 5 l + c to 6 l + c; planes 6 l + 5 (the uncertainty) start at zero.
      to.value().zero_();
      for (int level = 0; level < kFoveatedLevels; ++level)
        to.value()
            .narrow(1, level * kObservationChannelsWithUncertainty, kObservationChannels)
            .copy_(source.narrow(1, level * kObservationChannels, kObservationChannels));
    }
  return Status::Ok();
}

Status DdqnLearner::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::InvalidArgument(path + ": cannot open policy file");
  std::string header;
  std::getline(in, header);
  if (header.rfind("lakewatch-ddqn ", 0) != 0)
    return Status::InvalidArgument(path + ": not a Lakewatch policy file");
  const std::string expected = PolicyHeaderLine(config_.network, parameter_count());
  if (header != expected) {
    const std::string theirs = PolicyHeaderField(header, "architecture");
    if (theirs != config_.network.architecture)
      return Status::InvalidArgument(path + ": the policy's network is " + theirs +
                                     " but this run's is " + config_.network.architecture +
                                     " (network.architecture); train with the same architecture or "
                                     "choose a matching policy");
    if (!config_.network.map_agnostic() &&
        (PolicyHeaderField(header, "rows") != std::to_string(config_.network.rows) ||
         PolicyHeaderField(header, "cols") != std::to_string(config_.network.cols)))
      return Status::InvalidArgument(
          path + ": the policy was trained for maps of " + PolicyHeaderField(header, "rows") + "x" +
          PolicyHeaderField(header, "cols") + " cells and this map is " +
          std::to_string(config_.network.rows) + "x" + std::to_string(config_.network.cols) +
          "; use a map-agnostic (foveated) policy or train one for this map");
    return Status::InvalidArgument(path + ": the policy's network differs from this build's (" +
                                   header.substr(15) + " vs " + expected.substr(15) +
                                   "); it was made by another version of Lakewatch");
  }
  std::stringstream rest;
  rest << in.rdbuf();
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(rest);
    impl_->online->load(archive);
    torch::serialize::InputArchive target;
    if (archive.try_read("target", target)) {
      impl_->target->load(target);
    } else {  // a network-only file: the target starts as the online network
      torch::NoGradGuard no_grad;
      auto src = impl_->online->parameters();
      auto dst = impl_->target->parameters();
      for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
    }
    torch::serialize::InputArchive optimizer;
    if (archive.try_read("optimizer", optimizer)) impl_->optimizer->load(optimizer);
  } catch (const c10::Error& e) {
    return Status::InvalidArgument(path +
                                   ": cannot read the network: " + e.what_without_backtrace());
  }
  return Status::Ok();
}

}  // namespace lakewatch
