// A field mission driven over MAVLink (docs/field-link.md): one UDP socket per boat, a thread
// that reads them, posts each boat's sensor readings into the mission with its position
// (MissionService::AddReadings, as a client of the REST API would), replans at the link's
// rate when readings came in (MissionService::Next with routes of `horizon` moves), uploads
// each boat's new route (verified by read-back), the lake as the inclusion fence first, and
// logs every packet in and out of each boat in a .tlog.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/status.h"
#include "link/vehicle_link.h"

namespace lakewatch {

class MissionService;

struct LinkSettings {
  std::vector<LinkVehicleSpec> vehicles;
  int horizon = 6;            // moves in each uploaded route
  double replan_s = 1.0;      // at most one replan this often, when readings came in
  double lost_after_s = 2.0;  // no heartbeat for this long: the link is lost
  LinkLossPolicy on_link_loss = LinkLossPolicy::kHold;
  mavlink::TransferTiming timing;  // each wait of the mission protocol
};

struct FieldLinkView {
  std::string mission;
  bool running = false;
  std::string failure;  // why the link stopped, when it did
  LinkSettings settings;
  std::vector<VehicleLinkView> vehicles;
  int plans = 0;
  int readings_posted = 0, readings_refused = 0;
  std::string last_refusal;
  // A boat's reading in to its new route verified on the boat, ms (the latest 1 000).
  double latency_p50_ms = -1, latency_p95_ms = -1;
  int latency_samples = 0;
};

class FieldLink {
 public:
  // Opens every boat's socket (a bad endpoint or a port in use is refused in words) and
  // starts the link's thread. Logs go to `log_dir`/<vehicle>.tlog.
  static Result<std::unique_ptr<FieldLink>> Start(MissionService& missions, std::string mission,
                                                  LinkSettings settings, std::string log_dir);
  ~FieldLink();  // stops the thread, closes the sockets
  FieldLink(const FieldLink&) = delete;
  FieldLink& operator=(const FieldLink&) = delete;

  FieldLinkView View() const;
  // "upload" (the plan's route again, now), "hold" or "resume" (DO_SET_MODE HOLD or AUTO).
  Status Command(const std::string& vehicle, const std::string& command);
  // The vehicle's .tlog, or "" when it has none.
  std::string TlogPath(const std::string& vehicle) const;

 private:
  FieldLink(MissionService& missions, std::string mission, LinkSettings settings,
            std::string log_dir);
  void Run();
  void PostReadings();
  void Replan(double now);
  struct Boat;

  MissionService& missions_;
  const std::string mission_;
  const LinkSettings settings_;
  const std::string log_dir_;
  mutable std::mutex mutex_;  // guards everything below, held by the thread for each round
  std::vector<std::unique_ptr<Boat>> boats_;
  double last_plan_ = -1e9;
  bool readings_since_plan_ = false;
  double oldest_unplanned_ = -1;  // receipt time of the oldest reading not yet planned from
  std::vector<double> latencies_ms_;
  int plans_ = 0, posted_ = 0, refused_ = 0;
  std::string last_refusal_, failure_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace lakewatch
