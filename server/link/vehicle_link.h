// One boat's MAVLink link, without its socket (docs/field-link.md): heartbeats both ways and
// the link's state, the boat's position, mode and battery, its sensor readings, and the
// uploads of its fence and routes (engine/mavlink/mission_transfer.h), each verified by
// read-back. The owner (FieldLink) feeds it the boat's datagrams and the time, and sends what
// it gives back.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/grid_map.h"
#include "mavlink/mission_transfer.h"

namespace lakewatch {

// What happens when a boat's link is lost (no heartbeat for the link's lost_after_s).
enum class LinkLossPolicy {
  kHold,    // HOLD is sent while it is lost (a link that fails one way still carries it)
  kReturn,  // RTL is sent while lost, and every route ends with a return to launch
  kKeep,    // nothing is sent: the boat finishes the route it has
};
const char* LinkLossPolicyName(LinkLossPolicy p);

struct LinkVehicleSpec {
  std::string name;             // the mission's vehicle
  std::string endpoint;         // udp:HOST:PORT (we send first) or udpin:HOST:PORT (we listen)
  std::string sensor = "CONC";  // the NAMED_VALUE_FLOAT that carries its readings
};

struct LinkReading {
  double time = 0;      // the boat's clock, s (time_boot_ms of the message)
  double received = 0;  // ours, s (steady clock)
  LonLat position;
  double value = 0;
};

struct VehicleLinkView {
  std::string name, endpoint, sensor;
  std::string state = "waiting";  // waiting (no heartbeat yet), connected, lost
  double heartbeat_age_s = -1;    // since its last heartbeat; -1: none yet
  std::string mode;               // its custom mode by name (AUTO, HOLD, ...)
  bool armed = false;
  int battery_percent = -1;  // -1: not sent
  std::optional<LonLat> position;
  int current_item = -1;              // MISSION_CURRENT
  int reached_item = -1;              // the last MISSION_ITEM_REACHED
  std::vector<LonLat> uploaded;       // the route on the boat, verified (item 1 on)
  std::vector<LonLat> uploading;      // the route being sent, while it is
  std::string upload_state = "none";  // none, pending, uploading, reading back, verified, failed
  std::string upload_failure;
  std::string last_upload_failure;  // the latest failed upload's reason (later ones may pass)
  std::string fence_state = "none";
  std::string fence_failure;
  int readings = 0;  // sensor messages taken
  int uploads_verified = 0, uploads_failed = 0;
  std::string last_command;  // what was last sent by request or by the loss policy
};

class VehicleLink {
 public:
  using Send = mavlink::MissionTransfer::Send;

  VehicleLink(LinkVehicleSpec spec, mavlink::TransferTiming timing);

  const LinkVehicleSpec& spec() const { return spec_; }
  // A datagram from the boat.
  void OnBytes(const uint8_t* bytes, size_t n, double now, const Send& send);
  // Our heartbeat each second, the transfers' retries, the link's state and its loss policy.
  void Tick(double now, double lost_after_s, LinkLossPolicy policy, const Send& send);
  std::vector<LinkReading> TakeReadings();

  bool connected() const { return state_ == State::kConnected; }
  bool has_position() const { return position_.has_value(); }
  // Free to take an upload: connected, the fence done, no upload under way.
  bool CanUpload() const;
  // Uploads the fence's items (inclusion polygons), once connected.
  void UploadFence(std::vector<mavlink::MissionItemInt> items, double now, const Send& send);
  bool fence_done() const;
  // Connected with a position, and its fence never sent, or failed more than 3 s ago.
  bool FenceWanted(double now) const;
  // Uploads a route: item 0 home (where the boat was first seen), then a waypoint per move,
  // then a return to launch when `return_at_end`.
  void UploadRoute(const std::vector<LonLat>& route, bool return_at_end, double now,
                   const Send& send);
  // The route last verified on the boat, or being uploaded.
  const std::vector<LonLat>& route_sent() const { return route_sent_; }
  // HOLD, AUTO or RTL (DO_SET_MODE), sent on request and again until the boat shows it.
  void SetMode(uint32_t rover_mode, const std::string& why, const Send& send);
  // True once after a route upload was verified: when it was (the link's latency figure).
  std::optional<double> TakeVerifiedAt();

  VehicleLinkView View(double now) const;

 private:
  enum class State { kWaiting, kConnected, kLost };
  void OnFrame(const mavlink::Frame& f, double now, const Send& send);
  void SendMode(uint32_t rover_mode, const Send& send);

  LinkVehicleSpec spec_;
  mavlink::Sender sender_{255, 190};  // a ground station's ids
  mavlink::FrameParser parser_;
  mavlink::MissionTransfer route_, fence_;
  State state_ = State::kWaiting;
  uint8_t system_ = 0, component_ = 0;  // the boat's, from its heartbeat
  double last_heartbeat_ = -1, last_sent_heartbeat_ = -1e9, last_policy_ = -1e9;
  uint32_t mode_ = 0;
  bool armed_ = false;
  int battery_ = -1;
  std::optional<LonLat> position_, home_;
  int current_ = -1, reached_ = -1;
  std::vector<LinkReading> readings_;
  int readings_taken_ = 0;
  std::vector<LonLat> route_sent_, route_verified_;
  bool route_counted_ = true;
  std::optional<double> verified_at_;
  int uploads_verified_ = 0, uploads_failed_ = 0;
  std::string last_upload_failure_;
  std::string last_command_;
  // A mode asked for, sent again every half second until a heartbeat shows it (5 tries).
  std::optional<uint32_t> wanted_mode_;
  std::string wanted_why_;
  int wanted_tries_ = 0;
  double wanted_sent_ = -1e9;
};

}  // namespace lakewatch
