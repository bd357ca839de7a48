#include "link/field_link.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>

#include "link/link_json.h"
#include "mavlink/tlog.h"
#include "missions/mission_service.h"

namespace lakewatch {

using json = nlohmann::json;

namespace {
uint64_t EpochMicros() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}
}  // namespace

struct FieldLink::Boat {
  Boat(const LinkVehicleSpec& spec, mavlink::TransferTiming timing) : link(spec, timing) {}
  ~Boat() {
    if (fd >= 0) close(fd);
  }
  VehicleLink link;
  int fd = -1;
  sockaddr_in peer{};
  bool peer_known = false;  // udpin: learned from the boat's first datagram
  mavlink::TlogWriter tlog;
  std::string tlog_path;
  double upload_reading_at = -1;  // the reading its route under way was planned from
  bool force_upload = false;

  // A frame to the boat, logged as sent (nothing goes to a udpin boat not heard yet).
  void Send(const std::vector<uint8_t>& frame) {
    if (!peer_known) return;
    sendto(fd, frame.data(), frame.size(), 0, reinterpret_cast<const sockaddr*>(&peer),
           sizeof peer);
    tlog.Append(EpochMicros(), frame.data(), frame.size());
  }
};

namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// "udp:HOST:PORT" (we send to the boat first) or "udpin:HOST:PORT" (we listen there).
Status OpenEndpoint(const std::string& endpoint, int* fd, sockaddr_in* peer, bool* listen) {
  const std::string what = "endpoint \"" + endpoint + "\"";
  const size_t colon = endpoint.find(':');
  const size_t last = endpoint.rfind(':');
  if (colon == std::string::npos || last == colon)
    return Status::InvalidArgument(what + ": expected udp:HOST:PORT or udpin:HOST:PORT");
  const std::string scheme = endpoint.substr(0, colon);
  const std::string host = endpoint.substr(colon + 1, last - colon - 1);
  const std::string port_text = endpoint.substr(last + 1);
  if (scheme != "udp" && scheme != "udpin")
    return Status::InvalidArgument(what + ": the scheme must be udp or udpin, not " + scheme);
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (port_text.empty() || *end != '\0' || port < 1 || port > 65535)
    return Status::InvalidArgument(what + ": the port must be 1 to 65535");
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr)
    return Status::InvalidArgument(what + ": cannot resolve host " + host);
  sockaddr_in address = *reinterpret_cast<sockaddr_in*>(found->ai_addr);
  freeaddrinfo(found);
  address.sin_port = htons(static_cast<uint16_t>(port));
  *fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (*fd < 0) return Status::IoError(what + ": socket: " + std::strerror(errno));
  *listen = scheme == "udpin";
  if (*listen) {
    if (bind(*fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      const std::string why = std::strerror(errno);
      close(*fd);
      *fd = -1;
      return Status::Conflict(what + ": cannot listen there: " + why);
    }
  } else {
    *peer = address;
  }
  return Status::Ok();
}

// The lake's outline as fence items: each polygon's vertices, inclusion (or exclusion for a
// hole), param1 the polygon's vertex count (MAV_CMD_NAV_FENCE_POLYGON_VERTEX_*).
std::vector<mavlink::MissionItemInt> FenceItems(const json& geofence) {
  std::vector<mavlink::MissionItemInt> items;
  for (const json& polygon : geofence.value("polygons", json::array())) {
    const json& vertices = polygon["polygon"];
    const bool inclusion = polygon.value("inclusion", true);
    for (const json& v : vertices) {
      mavlink::MissionItemInt item;
      item.command = inclusion ? mavlink::kCmdFencePolygonVertexInclusion
                               : mavlink::kCmdFencePolygonVertexExclusion;
      item.frame = mavlink::kFrameGlobal;
      item.param1 = static_cast<float>(vertices.size());
      item.x = static_cast<int32_t>(std::lround(v[0].get<double>() * 1e7));
      item.y = static_cast<int32_t>(std::lround(v[1].get<double>() * 1e7));
      items.push_back(item);
    }
  }
  return items;
}

}  // namespace

FieldLink::FieldLink(MissionService& missions, std::string mission, LinkSettings settings,
                     std::string log_dir)
    : missions_(missions),
      mission_(std::move(mission)),
      settings_(std::move(settings)),
      log_dir_(std::move(log_dir)) {}

Result<std::unique_ptr<FieldLink>> FieldLink::Start(MissionService& missions, std::string mission,
                                                    LinkSettings settings, std::string log_dir) {
  std::unique_ptr<FieldLink> link(
      new FieldLink(missions, std::move(mission), std::move(settings), std::move(log_dir)));
  for (const LinkVehicleSpec& spec : link->settings_.vehicles) {
    auto boat = std::make_unique<Boat>(spec, link->settings_.timing);
    bool listen = false;
    Status opened = OpenEndpoint(spec.endpoint, &boat->fd, &boat->peer, &listen);
    if (!opened.ok()) {
      const std::string why = "vehicle " + spec.name + ": " + opened.message();
      return opened.code() == StatusCode::kConflict ? Status::Conflict(why)
             : opened.code() == StatusCode::kIo     ? Status::IoError(why)
                                                    : Status::InvalidArgument(why);
    }
    boat->peer_known = !listen;
    boat->tlog_path = link->log_dir_ + "/" + spec.name + ".tlog";
    if (!boat->tlog.Open(boat->tlog_path))
      return Status::IoError("vehicle " + spec.name + ": the link's log: " + boat->tlog.error());
    link->boats_.push_back(std::move(boat));
  }
  link->thread_ = std::thread([l = link.get()] { l->Run(); });
  return link;
}

FieldLink::~FieldLink() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void FieldLink::Run() {
  std::vector<pollfd> fds(boats_.size());
  for (size_t i = 0; i < boats_.size(); ++i) fds[i] = {boats_[i]->fd, POLLIN, 0};
  double last_post = 0;
  json geofence;
  if (Result<std::shared_ptr<Mission>> m = missions_.Get(mission_); m.ok())
    geofence = m.value()->GeoFence();
  while (!stop_) {
    poll(fds.data(), fds.size(), 10);
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = SteadySeconds();
    for (size_t i = 0; i < boats_.size(); ++i) {
      Boat& b = *boats_[i];
      auto send = [&b](const std::vector<uint8_t>& frame) { b.Send(frame); };
      uint8_t buffer[2048];
      for (;;) {
        sockaddr_in from{};
        socklen_t from_len = sizeof from;
        const ssize_t n =
            recvfrom(b.fd, buffer, sizeof buffer, 0, reinterpret_cast<sockaddr*>(&from), &from_len);
        if (n <= 0) break;
        if (!b.peer_known) {
          b.peer = from;
          b.peer_known = true;
        }
        b.tlog.Append(EpochMicros(), buffer, static_cast<size_t>(n));
        b.link.OnBytes(buffer, static_cast<size_t>(n), now, send);
      }
      b.link.Tick(now, settings_.lost_after_s, settings_.on_link_loss, send);
      if (b.link.FenceWanted(now)) {
        std::vector<mavlink::MissionItemInt> fence = FenceItems(geofence);
        if (!fence.empty()) b.link.UploadFence(std::move(fence), now, send);
      }
      if (std::optional<double> verified = b.link.TakeVerifiedAt()) {
        if (b.upload_reading_at >= 0) {
          latencies_ms_.push_back(1000.0 * (*verified - b.upload_reading_at));
          if (latencies_ms_.size() > 1000) latencies_ms_.erase(latencies_ms_.begin());
        }
        b.upload_reading_at = -1;
      }
    }
    if (now - last_post >= 0.05) {
      PostReadings();
      last_post = now;
    }
    Replan(now);
  }
}

void FieldLink::PostReadings() {
  json readings = json::array();
  double oldest = -1;
  for (auto& boat : boats_) {
    std::vector<LinkReading> taken = boat->link.TakeReadings();
    for (const LinkReading& r : taken)
      if (oldest < 0 || r.received < oldest) oldest = r.received;
    AppendReadings(boat->link.spec().name, std::move(taken), &readings);
  }
  if (readings.empty()) return;
  Result<ReadingsReport> report =
      missions_.AddReadings(mission_, json{{"readings", readings}}.dump(), false);
  if (!report.ok()) {
    refused_ += static_cast<int>(readings.size());
    last_refusal_ = report.message();
    return;
  }
  posted_ += report.value().accepted;
  refused_ += report.value().refused;
  for (const ReadingOutcome& item : report.value().items)
    if (item.status == "refused") last_refusal_ = item.reason;
  if (report.value().accepted > 0) {
    readings_since_plan_ = true;
    if (oldest_unplanned_ < 0) oldest_unplanned_ = oldest;
  }
}

void FieldLink::Replan(double now) {
  bool forced = false;
  for (auto& b : boats_) forced = forced || (b->force_upload && b->link.CanUpload());
  if (!forced && (!readings_since_plan_ || now - last_plan_ < settings_.replan_s)) return;
  Result<FieldPlan> plan = missions_.Next(mission_, settings_.horizon);
  last_plan_ = now;
  if (!plan.ok()) {
    failure_ = "planning: " + plan.message();
    return;
  }
  ++plans_;
  const double planned_from = oldest_unplanned_;
  readings_since_plan_ = false;
  oldest_unplanned_ = -1;
  for (auto& b : boats_) {
    const VehicleWaypoint* v = nullptr;
    for (const VehicleWaypoint& w : plan.value().vehicles)
      if (w.name == b->link.spec().name) v = &w;
    if (v == nullptr || !v->active || v->route.empty()) continue;
    std::vector<LonLat> route;
    for (const RouteMove& move : v->route)
      if (move.to.lonlat) route.push_back(*move.to.lonlat);
    auto same = [](const std::vector<LonLat>& a, const std::vector<LonLat>& c) {
      if (a.size() != c.size()) return false;
      for (size_t k = 0; k < a.size(); ++k)
        if (a[k].lon != c[k].lon || a[k].lat != c[k].lat) return false;
      return true;
    };
    if (!b->link.CanUpload() || (!b->force_upload && same(route, b->link.route_sent()))) continue;
    auto send = [&b](const std::vector<uint8_t>& frame) { b->Send(frame); };
    b->force_upload = false;
    b->upload_reading_at = planned_from;
    b->link.UploadRoute(route, settings_.on_link_loss == LinkLossPolicy::kReturn, now, send);
  }
}

FieldLinkView FieldLink::View() const {
  std::lock_guard<std::mutex> lock(mutex_);
  FieldLinkView view;
  view.mission = mission_;
  view.running = !stop_;
  view.failure = failure_;
  view.settings = settings_;
  const double now = SteadySeconds();
  for (const auto& b : boats_) view.vehicles.push_back(b->link.View(now));
  view.plans = plans_;
  view.readings_posted = posted_;
  view.readings_refused = refused_;
  view.last_refusal = last_refusal_;
  std::vector<double> ms = latencies_ms_;
  view.latency_samples = static_cast<int>(ms.size());
  if (!ms.empty()) {
    std::sort(ms.begin(), ms.end());
    view.latency_p50_ms = ms[ms.size() / 2];
    view.latency_p95_ms = ms[std::min(ms.size() - 1, static_cast<size_t>(0.95 * ms.size()))];
  }
  return view;
}

Status FieldLink::Command(const std::string& vehicle, const std::string& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& b : boats_) {
    if (b->link.spec().name != vehicle) continue;
    if (!b->link.connected())
      return Status::Conflict("vehicle " + vehicle + ": its link is not connected");
    auto send = [&b](const std::vector<uint8_t>& frame) { b->Send(frame); };
    if (command == "upload") {
      b->force_upload = true;
    } else if (command == "hold") {
      b->link.SetMode(mavlink::kRoverHold, "asked", send);
    } else if (command == "resume") {
      b->link.SetMode(mavlink::kRoverAuto, "asked", send);
    } else {
      return Status::InvalidArgument("command \"" + command +
                                     "\": expected upload, hold or resume");
    }
    return Status::Ok();
  }
  return Status::NotFound("vehicle " + vehicle + ": not on this mission's link");
}

std::string FieldLink::TlogPath(const std::string& vehicle) const {
  for (const auto& b : boats_)
    if (b->link.spec().name == vehicle) return b->tlog_path;
  return "";
}

}  // namespace lakewatch
