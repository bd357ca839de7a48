// Torch's distributed layer lives here only (with ddqn_learner.cc, the torch units).
#include "rl/distributed_training.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <torch/torch.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "core/atomic_file.h"
#include "core/json_file.h"
#include "core/keep_freed_memory.h"
#include "rl/ddqn_learner.h"
#include "rl/training_run.h"

namespace lakewatch {

namespace {

constexpr int kTagSize = 1, kTagPayload = 2, kTagWeights = 3;

using Clock = std::chrono::steady_clock;

std::string Short(const std::exception& e) {
  std::string s = e.what();
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

// The rendezvous (the learner's TCPStore) and the process group, or why they failed.
struct Connection {
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
};
Result<Connection> Connect(const DistributedOptions& o, const std::string& role) {
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000));
  try {
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<uint16_t>(o.port);
    store_options.isServer = o.rank == 0;
    store_options.numWorkers = o.world_size;
    store_options.timeout = timeout;
    Connection c;
    c.store = c10::make_intrusive<c10d::TCPStore>(o.host, store_options);
    auto options = c10d::ProcessGroupGloo::Options::create(timeout);
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(o.host));
    c.pg = c10::make_intrusive<c10d::ProcessGroupGloo>(c.store, o.rank, o.world_size, options);
    return c;
  } catch (const std::exception& e) {
    return Status::InvalidArgument(role + ": rendezvous on " + o.host + ":" +
                                   std::to_string(o.port) + " failed: " + Short(e));
  }
}

// The store key under which the learner tells actor `rank` its first episode.
std::string FirstEpisodeKey(int rank) { return "lakewatch/first_episode/" + std::to_string(rank); }

// The learner's counters in its checkpoint (learner.json).
nlohmann::json CountersToJson(const LearnerReport& r, int version) {
  nlohmann::json by_actor = nlohmann::json::object(), versions = nlohmann::json::object();
  for (const auto& [rank, n] : r.episodes_by_actor) by_actor[std::to_string(rank)] = n;
  for (const auto& [rank, v] : r.latest_weights_version_by_actor)
    versions[std::to_string(rank)] = v;
  return {{"episodes", r.episodes},         {"transitions", r.transitions},
          {"fleet_steps", r.fleet_steps},   {"updates", r.updates},
          {"weights_sent", r.weights_sent}, {"version", version},
          {"episodes_by_actor", by_actor},  {"weights_version_by_actor", versions}};
}

Status CountersFromJson(const std::string& path, LearnerReport& r, int& version) {
  Result<nlohmann::json> read = ReadJsonFile(path, "learner counters");
  if (!read.ok()) return read.status();
  const nlohmann::json& j = read.value();
  try {
    r.episodes = j.at("episodes").get<int>();
    r.transitions = j.at("transitions").get<int64_t>();
    r.fleet_steps = j.at("fleet_steps").get<int64_t>();
    r.updates = j.at("updates").get<int>();
    r.weights_sent = j.at("weights_sent").get<int>();
    version = j.at("version").get<int>();
    for (const auto& [rank, n] : j.at("episodes_by_actor").items())
      r.episodes_by_actor[std::stoi(rank)] = n.get<int>();
    for (const auto& [rank, v] : j.at("weights_version_by_actor").items())
      r.latest_weights_version_by_actor[std::stoi(rank)] = v.get<int>();
  } catch (const std::exception& e) {
    return Status::InvalidArgument(path + ": " + Short(e));
  }
  if (r.episodes < 0 || r.updates < 0 || version < 0)
    return Status::InvalidArgument(path + ": negative counters");
  return Status::Ok();
}

void Send(c10d::ProcessGroupGloo& pg, at::Tensor t, int to, int tag) {
  std::vector<at::Tensor> v = {std::move(t)};
  pg.send(v, to, tag)->wait();
}

at::Tensor Receive(c10d::ProcessGroupGloo& pg, at::Tensor into, int from, int tag) {
  std::vector<at::Tensor> v = {std::move(into)};
  pg.recv(v, from, tag)->wait();
  return v[0];
}

// The weights message: [version, parameters...]; version -1 means "stop".
at::Tensor WeightsMessage(float version, const std::vector<float>& flat) {
  at::Tensor t = torch::empty({static_cast<int64_t>(flat.size()) + 1}, torch::kFloat32);
  float* p = t.data_ptr<float>();
  p[0] = version;
  std::copy(flat.begin(), flat.end(), p + 1);
  return t;
}

}  // namespace

Status ParseRendezvous(const std::string& text, DistributedOptions& options) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size() ||
      text.find_first_not_of("0123456789", colon + 1) != std::string::npos)
    return Status::InvalidArgument("--rendezvous: expected HOST:PORT, got \"" + text + "\"");
  const int port = std::stoi(text.substr(colon + 1));
  if (port < 1 || port > 65535) return Status::InvalidArgument("--rendezvous: port out of range");
  options.host = text.substr(0, colon);
  options.port = port;
  return Status::Ok();
}

double ApeXEpsilon(int actor, int actors) {
  if (actors <= 1) return 0.4;
  return std::pow(0.4, 1.0 + 7.0 * actor / (actors - 1));
}

Result<LearnerReport> RunLearner(const TrainingConfig& config, GridMap map, const std::string& dir,
                                 const DistributedOptions& options, const LearnerHooks& hooks) {
  if (options.world_size < 2)
    return Status::InvalidArgument("learner: --world-size must be at least 2");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create: " + ec.message());
  ConfigureTorchForCpu();
  const KeepFreedMemory keep_freed_memory;
  const int water = static_cast<int>(map.water_cells().size());
  Result<std::unique_ptr<DdqnTrainer>> made = DdqnTrainer::Create(config, std::move(map));
  if (!made.ok()) return made.status();
  DdqnTrainer& trainer = *made.value();
  DdqnLearner& learner = trainer.learner();
  ReplayBuffer buffer = config.learner.network.map_agnostic()
                            ? ReplayBuffer::ForFoveatedViews(
                                  config.replay, config.learner.network.observation_channels())
                            : ReplayBuffer(config.replay, water, config.environment.num_agents());
  LearnerReport report;
  int version = 0;
  const std::string counters = dir + "/checkpoint/learner.json";
  if (options.resume) {
    if (!std::filesystem::exists(counters))
      return Status::InvalidArgument(dir +
                                     "/checkpoint: no learner checkpoint (learner.json) to resume");
    LW_RETURN_IF_ERROR(CountersFromJson(counters, report, version));
    LW_RETURN_IF_ERROR(learner.Load(dir + "/checkpoint/policy.pt"));
    std::ifstream replay(dir + "/checkpoint/replay.bin", std::ios::binary);
    std::stringstream blob;
    blob << replay.rdbuf();
    if (Status st = buffer.Deserialize(blob.str()); !st.ok())
      return Status::InvalidArgument(dir + "/checkpoint/replay.bin: " + st.message());
    LW_RETURN_IF_ERROR(KeepLogRowsUpTo(dir + "/log.csv", report.episodes));
  }
  Result<Connection> connected = Connect(options, "learner");
  if (!connected.ok()) return connected.status();
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg = connected.value().pg;
  for (int r = 1; r < options.world_size; ++r) {
    const std::string first = std::to_string(report.episodes_by_actor[r]);
    connected.value().store->set(FirstEpisodeKey(r),
                                 std::vector<uint8_t>(first.begin(), first.end()));
  }
  const bool fresh_log = !options.resume || !std::filesystem::exists(dir + "/log.csv");
  std::ofstream log(dir + "/log.csv", fresh_log ? std::ios::trunc : std::ios::app);
  if (fresh_log)
    log << "received,actor,actor_episode,return,length,weights_version,buffer,updates\n";
  std::mutex mutex;
  std::deque<ActorEpisode> inbox;
  std::vector<char> alive(options.world_size, 1);
  alive[0] = 0;
  int live = options.world_size - 1;
  std::vector<std::thread> receivers;

  auto lose = [&](int rank, const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!alive[rank]) return;
    alive[rank] = 0;
    --live;
    report.lost_actors.push_back(rank);
    if (hooks.on_actor_lost) hooks.on_actor_lost(rank, why);
  };
  auto broadcast = [&](float message_version) {
    const std::vector<float> flat = learner.FlatParameters();
    for (int r = 1; r < options.world_size; ++r) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!alive[r]) continue;
      }
      try {
        Send(*pg, WeightsMessage(message_version, flat), r, kTagWeights);
      } catch (const std::exception& e) {
        lose(r, "sending weights failed: " + Short(e));
      }
    }
  };
  const auto started = Clock::now();
  broadcast(static_cast<float>(version));  // everyone starts from the learner's network
  // One receiving thread per actor: a dead actor ends only its own thread.
  for (int r = 1; r < options.world_size; ++r)
    receivers.emplace_back([&, r] {
      try {
        while (true) {
          at::Tensor size = Receive(*pg, torch::zeros({1}, torch::kInt64), r, kTagSize);
          const int64_t n = size.data_ptr<int64_t>()[0];
          if (n < 0) break;  // the actor was told to stop and has stopped
          at::Tensor bytes = Receive(*pg, torch::empty({n}, torch::kUInt8), r, kTagPayload);
          std::string blob(reinterpret_cast<const char*>(bytes.data_ptr<uint8_t>()),
                           static_cast<size_t>(n));
          Result<ActorEpisode> e = DecodeActorEpisode(blob);
          if (!e.ok()) throw std::runtime_error(e.message());
          std::lock_guard<std::mutex> lock(mutex);
          inbox.push_back(e.take());
        }
        std::lock_guard<std::mutex> lock(mutex);
        if (alive[r]) alive[r] = 0, --live;
      } catch (const std::exception& e) {
        lose(r, Short(e));
      }
    });

  // The learner's checkpoint, as single-process training writes it: network, target and
  // optimizer, and the replay buffer, each atomically.
  auto checkpoint = [&]() -> Status {
    std::error_code mkdir;
    std::filesystem::create_directories(dir + "/checkpoint", mkdir);
    if (mkdir) return Status::IoError(dir + "/checkpoint: cannot create: " + mkdir.message());
    Status st = learner.Save(dir + "/checkpoint/policy.pt");
    if (st.ok()) st = WriteFileAtomically(dir + "/checkpoint/replay.bin", buffer.Serialize());
    // The counters last: a checkpoint is whole once they name it.
    if (st.ok()) st = WriteFileAtomically(counters, CountersToJson(report, version).dump(1) + "\n");
    return st;
  };
  Status failure = Status::Ok();
  Rng rng = Rng::ForStream(config.environment.seed, static_cast<uint64_t>(report.updates),
                           Stream::kExploration, 7);
  while (true) {
    std::deque<ActorEpisode> arrived;
    int alive_now;
    {
      std::lock_guard<std::mutex> lock(mutex);
      arrived.swap(inbox);
      alive_now = live;
    }
    for (ActorEpisode& e : arrived) {
      if (report.episodes >= config.episodes) break;
      for (size_t i = 0; i < e.transitions.size(); ++i)
        buffer.Add(e.transitions[i], e.td_errors[i]);
      report.transitions += static_cast<int64_t>(e.transitions.size());
      report.fleet_steps += e.length;
      ++report.episodes;
      ++report.episodes_by_actor[e.actor];
      report.latest_weights_version_by_actor[e.actor] = e.weights_version;
      log << report.episodes << "," << e.actor << "," << e.episode << "," << e.episode_return << ","
          << e.length << "," << e.weights_version << "," << buffer.size() << "," << report.updates
          << "\n"
          << std::flush;
      if (hooks.on_episode) hooks.on_episode(e);
      if (config.checkpoint_every > 0 && report.episodes % config.checkpoint_every == 0 &&
          failure.ok())
        failure = checkpoint();
    }
    if (!failure.ok() || report.episodes >= config.episodes || (alive_now == 0 && arrived.empty()))
      break;
    if (hooks.should_stop && hooks.should_stop()) {
      report.stopped = true;
      break;
    }
    // One gradient step per train_every fleet steps' worth of transitions (4 agents a step).
    const int64_t allowed = report.transitions / (static_cast<int64_t>(config.train_every) *
                                                  config.environment.num_agents());
    if (buffer.size() >= config.batch_size && report.updates < allowed) {
      const double beta =
          ScheduledBeta(config, static_cast<double>(report.episodes) / config.episodes);
      TrainOnReplay(learner, buffer, config.batch_size, beta, rng);
      ++report.updates;
      if (report.updates % options.weights_every == 0) {
        broadcast(static_cast<float>(++version));
        ++report.weights_sent;
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  report.wall_seconds = std::chrono::duration<double>(Clock::now() - started).count();
  broadcast(-1.0f);  // stop
  for (std::thread& t : receivers) t.join();
  if (!failure.ok()) return failure;
  Status st = checkpoint();
  if (st.ok()) st = learner.Save(dir + "/policy.pt", /*training_state=*/false);
  if (!st.ok()) return st;
  return report;
}

Result<ActorReport> RunActor(const TrainingConfig& config, GridMap map,
                             const DistributedOptions& options) {
  if (options.rank < 1 || options.rank >= options.world_size)
    return Status::InvalidArgument("actor: --rank must be in [1, " +
                                   std::to_string(options.world_size - 1) + "]");
  ConfigureTorchForCpu();
  const KeepFreedMemory keep_freed_memory;
  Result<std::unique_ptr<DdqnTrainer>> made = DdqnTrainer::Create(config, std::move(map));
  if (!made.ok()) return made.status();
  DdqnTrainer& trainer = *made.value();
  std::vector<Transition> collected;
  const int actors = options.world_size - 1, index = options.rank - 1;
  Result<Connection> connected = Connect(options, "actor");
  if (!connected.ok()) return connected.status();
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg = connected.value().pg;
  int first_episode = 0;
  try {
    const std::vector<uint8_t> first = connected.value().store->get(FirstEpisodeKey(options.rank));
    first_episode = std::stoi(std::string(first.begin(), first.end()));
  } catch (const std::exception& e) {
    return Status::InvalidArgument("actor: the learner did not say where to start: " + Short(e));
  }
  trainer.BecomeActor([&](Transition t) { collected.push_back(std::move(t)); },
                      ApeXEpsilon(index, actors), static_cast<uint64_t>(options.rank) << 32,
                      first_episode);
  std::mutex network;  // the local copy: played with, or replaced by new weights
  std::condition_variable first_weights;
  std::atomic<bool> stop{false};
  std::atomic<int> version{-1};
  ActorReport report;
  std::string failure;
  const int64_t parameters = trainer.learner().parameter_count();
  std::thread weights([&] {
    try {
      while (!stop) {
        at::Tensor t =
            Receive(*pg, torch::empty({parameters + 1}, torch::kFloat32), 0, kTagWeights);
        const float* p = t.data_ptr<float>();
        if (p[0] < 0) {
          stop = true;
          break;
        }
        std::vector<float> flat(p + 1, p + 1 + parameters);
        std::lock_guard<std::mutex> lock(network);
        trainer.learner().SetFlatParameters(flat);
        version = static_cast<int>(p[0]);
        ++report.weights_received;
        first_weights.notify_all();
      }
    } catch (const std::exception& e) {
      failure = "the learner is gone: " + Short(e);
      stop = true;
    }
    first_weights.notify_all();
  });
  {
    std::unique_lock<std::mutex> lock(network);
    first_weights.wait(lock, [&] { return version >= 0 || stop; });
  }
  try {
    while (!stop) {
      ActorEpisode e;
      {
        std::lock_guard<std::mutex> lock(network);
        collected.clear();
        const EpisodeLog log = trainer.RunEpisode();
        e.actor = options.rank;
        e.episode = log.episode;
        e.episode_return = log.episode_return;
        e.length = log.length;
        e.weights_version = version;
        e.transitions = std::move(collected);
        e.td_errors = trainer.learner().TdErrors(e.transitions);
      }
      const std::string blob = EncodeActorEpisode(e);
      at::Tensor size = torch::full({1}, static_cast<int64_t>(blob.size()), torch::kInt64);
      at::Tensor bytes = torch::empty({static_cast<int64_t>(blob.size())}, torch::kUInt8);
      std::memcpy(bytes.data_ptr<uint8_t>(), blob.data(), blob.size());
      Send(*pg, size, 0, kTagSize);
      Send(*pg, bytes, 0, kTagPayload);
      ++report.episodes;
      if (trainer.done()) break;  // its own episode budget (config.episodes) spent
    }
    // Tell the learner this actor is finished, then wait for its stop if not yet sent.
    Send(*pg, torch::full({1}, int64_t{-1}, torch::kInt64), 0, kTagSize);
  } catch (const std::exception& e) {
    if (failure.empty()) failure = "sending to the learner failed: " + Short(e);
  }
  weights.join();
  if (!failure.empty() && report.episodes == 0) return Status::InvalidArgument("actor: " + failure);
  return report;
}

Result<int> FreeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return Status::IoError("train: cannot open a socket to find a free port");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  const bool found = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
                     ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  ::close(fd);
  if (!found) return Status::IoError("train: no free TCP port on loopback for the rendezvous");
  return static_cast<int>(ntohs(addr.sin_port));
}

}  // namespace lakewatch
