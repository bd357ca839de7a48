#include "link/vehicle_link.h"

#include <cmath>

namespace lakewatch {

using namespace mavlink;  // NOLINT: the protocol's names read best unqualified here

const char* LinkLossPolicyName(LinkLossPolicy p) {
  switch (p) {
    case LinkLossPolicy::kHold:
      return "hold";
    case LinkLossPolicy::kReturn:
      return "return";
    case LinkLossPolicy::kKeep:
      return "keep";
  }
  return "?";
}

VehicleLink::VehicleLink(LinkVehicleSpec spec, TransferTiming timing)
    : spec_(std::move(spec)),
      route_(kMissionTypeMission, timing),
      fence_(kMissionTypeFence, timing) {}

void VehicleLink::OnBytes(const uint8_t* bytes, size_t n, double now, const Send& send) {
  std::vector<Frame> frames;
  parser_.Feed(bytes, n, &frames);
  for (const Frame& f : frames) OnFrame(f, now, send);
}

void VehicleLink::OnFrame(const Frame& f, double now, const Send& send) {
  Heartbeat hb;
  if (Unpack(f, &hb)) {
    if (hb.type == kMavTypeGcs) return;  // another ground station on the same link
    system_ = f.system;
    component_ = f.component;
    last_heartbeat_ = now;
    state_ = State::kConnected;
    mode_ = hb.custom_mode;
    armed_ = (hb.base_mode & kModeFlagSafetyArmed) != 0;
    return;
  }
  if (system_ != 0 && f.system != system_) return;  // not our boat
  GlobalPositionInt p;
  SysStatus status;
  NamedValueFloat value;
  MissionCurrent current;
  MissionItemReached reached;
  if (Unpack(f, &p)) {
    position_ = LonLat{p.lon / 1e7, p.lat / 1e7};
    if (!home_) home_ = position_;
  } else if (Unpack(f, &status)) {
    battery_ = status.battery_remaining;
  } else if (Unpack(f, &value)) {
    // A reading needs a place: before the first position it cannot be put on the map.
    if (value.name == spec_.sensor && position_ && std::isfinite(value.value))
      readings_.push_back({value.time_boot_ms / 1000.0, now, *position_, value.value});
  } else if (Unpack(f, &current)) {
    current_ = current.seq;
  } else if (Unpack(f, &reached)) {
    reached_ = reached.seq;
  } else {
    route_.OnFrame(f, now, sender_, send);
    fence_.OnFrame(f, now, sender_, send);
  }
}

void VehicleLink::Tick(double now, double lost_after_s, LinkLossPolicy policy, const Send& send) {
  if (now - last_sent_heartbeat_ >= 1.0) {
    Heartbeat hb;
    hb.type = kMavTypeGcs;
    hb.autopilot = kAutopilotInvalid;
    hb.system_status = 4;  // MAV_STATE_ACTIVE
    send(sender_.Encode(hb));
    last_sent_heartbeat_ = now;
  }
  if (state_ == State::kConnected && now - last_heartbeat_ > lost_after_s) state_ = State::kLost;
  if (state_ == State::kLost && now - last_policy_ >= 1.0 && policy != LinkLossPolicy::kKeep) {
    SetMode(policy == LinkLossPolicy::kHold ? kRoverHold : kRoverRtl, "link lost", send);
    last_policy_ = now;
  }
  if (wanted_mode_ && mode_ == *wanted_mode_ && last_heartbeat_ > wanted_sent_)
    wanted_mode_.reset();
  if (wanted_mode_ && state_ == State::kConnected && now - wanted_sent_ >= 0.5) {
    if (++wanted_tries_ > 5) {
      last_command_ =
          RoverModeName(*wanted_mode_) + " (" + wanted_why_ + "): not taken after 5 tries";
      wanted_mode_.reset();
    } else {
      SendMode(*wanted_mode_, send);
      wanted_sent_ = now;
    }
  }
  route_.OnTick(now, sender_, send);
  fence_.OnTick(now, sender_, send);
  if (!route_counted_ &&
      (route_.state() == TransferState::kVerified || route_.state() == TransferState::kFailed)) {
    route_counted_ = true;
    if (route_.state() == TransferState::kVerified) {
      ++uploads_verified_;
      route_verified_ = route_sent_;
      verified_at_ = route_.finished_at();
    } else {
      ++uploads_failed_;
      last_upload_failure_ = route_.failure();
    }
  }
}

std::vector<LinkReading> VehicleLink::TakeReadings() {
  readings_taken_ += static_cast<int>(readings_.size());
  std::vector<LinkReading> out;
  out.swap(readings_);
  return out;
}

bool VehicleLink::fence_done() const {
  return fence_.state() == TransferState::kVerified || fence_.state() == TransferState::kFailed;
}

bool VehicleLink::FenceWanted(double now) const {
  if (state_ != State::kConnected || !position_) return false;
  return fence_.state() == TransferState::kIdle ||
         (fence_.state() == TransferState::kFailed && now - fence_.finished_at() > 3.0);
}

bool VehicleLink::CanUpload() const {
  const bool busy =
      route_.state() == TransferState::kUploading || route_.state() == TransferState::kReadingBack;
  return state_ == State::kConnected && home_ && fence_done() && !busy;
}

namespace {
MissionItemInt Waypoint(const LonLat& p, uint16_t command, uint8_t frame) {
  MissionItemInt item;
  item.command = command;
  item.frame = frame;
  item.x = static_cast<int32_t>(std::lround(p.lat * 1e7));
  item.y = static_cast<int32_t>(std::lround(p.lon * 1e7));
  item.autocontinue = 1;
  return item;
}
}  // namespace

void VehicleLink::UploadFence(std::vector<MissionItemInt> items, double now, const Send& send) {
  fence_.Start(std::move(items), system_, component_, now, sender_, send);
}

void VehicleLink::UploadRoute(const std::vector<LonLat>& route, bool return_at_end, double now,
                              const Send& send) {
  std::vector<MissionItemInt> items;
  items.push_back(Waypoint(*home_, kCmdNavWaypoint, kFrameGlobal));  // item 0: home
  for (const LonLat& p : route)
    items.push_back(Waypoint(p, kCmdNavWaypoint, kFrameGlobalRelativeAltInt));
  if (return_at_end) {
    MissionItemInt rtl;
    rtl.command = kCmdNavReturnToLaunch;
    rtl.frame = kFrameGlobalRelativeAltInt;
    items.push_back(rtl);
  }
  route_sent_ = route;
  route_counted_ = false;
  route_.Start(std::move(items), system_, component_, now, sender_, send);
}

void VehicleLink::SetMode(uint32_t rover_mode, const std::string& why, const Send& send) {
  SendMode(rover_mode, send);
  last_command_ = RoverModeName(rover_mode) + " (" + why + ")";
  wanted_mode_ = rover_mode;
  wanted_why_ = why;
  wanted_tries_ = 1;
  wanted_sent_ = last_heartbeat_;  // a heartbeat after this one must show it
}

void VehicleLink::SendMode(uint32_t rover_mode, const Send& send) {
  CommandLong c;
  c.command = kCmdDoSetMode;
  c.target_system = system_;
  c.target_component = component_;
  c.param[0] = kModeFlagCustomModeEnabled;
  c.param[1] = static_cast<float>(rover_mode);
  send(sender_.Encode(c));
}

std::optional<double> VehicleLink::TakeVerifiedAt() {
  std::optional<double> at = verified_at_;
  verified_at_.reset();
  return at;
}

VehicleLinkView VehicleLink::View(double now) const {
  VehicleLinkView v;
  v.name = spec_.name;
  v.endpoint = spec_.endpoint;
  v.sensor = spec_.sensor;
  v.state = state_ == State::kWaiting     ? "waiting"
            : state_ == State::kConnected ? "connected"
                                          : "lost";
  v.heartbeat_age_s = last_heartbeat_ < 0 ? -1 : now - last_heartbeat_;
  v.mode = last_heartbeat_ < 0 ? "" : RoverModeName(mode_);
  v.armed = armed_;
  v.battery_percent = battery_;
  v.position = position_;
  v.current_item = current_;
  v.reached_item = reached_;
  v.uploaded = route_verified_;
  const TransferState s = route_.state();
  if (s == TransferState::kUploading || s == TransferState::kReadingBack) v.uploading = route_sent_;
  v.upload_state = s == TransferState::kIdle ? "none" : TransferStateName(s);
  v.upload_failure = route_.failure();
  v.last_upload_failure = last_upload_failure_;
  v.fence_state =
      fence_.state() == TransferState::kIdle ? "none" : TransferStateName(fence_.state());
  v.fence_failure = fence_.failure();
  v.readings = readings_taken_ + static_cast<int>(readings_.size());
  v.uploads_verified = uploads_verified_;
  v.uploads_failed = uploads_failed_;
  v.last_command = last_command_;
  return v;
}

}  // namespace lakewatch
