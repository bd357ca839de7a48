// The field link's routes (docs/field-link.md): start a mission's MAVLink link, read its
// state, command a boat, download a boat's .tlog, stop it; and the links a restart opens again.
#include <cstdio>
#include <filesystem>

#include "api/api_json.h"
#include "core/atomic_file.h"
#include "core/json_file.h"
#include "http/api_server_impl.h"
#include "link/link_json.h"
#include "link/tlog_replay.h"

namespace lakewatch {

using json = nlohmann::json;

namespace fs = std::filesystem;

namespace {

constexpr const char* kLinkSettingsFile = "/link.json";

// A link of mission `id` on `missions`' field mission, checked as POST .../link checks it:
// a field mission, and each boat one of its vehicles.
Status CheckLinkFits(MissionService& missions, const std::string& id,
                     const LinkSettings& settings) {
  MissionView mission;
  LW_ASSIGN_OR_RETURN(mission, missions.State(id));
  if (mission.mode != "field")
    return Status::InvalidArgument("mission " + id +
                                   " is a simulation: only field missions have boats");
  const json spec = json::parse(mission.spec_json, nullptr, false);
  for (const LinkVehicleSpec& v : settings.vehicles) {
    bool known = false;
    if (spec.is_object() && spec.contains("vehicles"))
      for (const json& mv : spec["vehicles"]) known = known || mv.value("name", "") == v.name;
    if (!known)
      return Status::InvalidArgument("link.vehicles: " + v.name + " is not a vehicle of mission " +
                                     id);
  }
  return Status::Ok();
}

}  // namespace

// Every link whose settings are kept (POST .../link kept them, DELETE .../link removes them)
// is opened again, as it was asked for: the boats go on being driven after a restart. One that
// cannot be opened (its port taken, its mission gone) is logged and kept with its reason, which
// the mission's state and GET .../link give; the next restart tries it again.
void ApiServer::Impl::ReopenLinks() {
  std::error_code ec;
  const fs::path root = options.data_dir + "/links";
  if (!fs::is_directory(root, ec)) return;
  for (const fs::directory_entry& entry : fs::directory_iterator(root, ec)) {
    const std::string id = entry.path().filename().string();
    const std::string kept = entry.path().string() + kLinkSettingsFile;
    if (!fs::exists(kept, ec)) continue;  // a link that was stopped: its .tlogs only
    UnopenedLink unopened;
    Status opened = [&]() -> Status {
      json body;
      LW_ASSIGN_OR_RETURN(body, ReadJsonFile(kept, "link settings"));
      LinkSettings settings;
      LW_ASSIGN_OR_RETURN(settings, LinkSettingsFromJson(body));
      unopened.settings = settings;
      LW_RETURN_IF_ERROR(CheckLinkFits(*missions, id, settings));
      std::unique_ptr<FieldLink> link;
      LW_ASSIGN_OR_RETURN(link, FieldLink::Start(*missions, id, settings, entry.path().string()));
      std::lock_guard<std::mutex> lock(links_mutex);
      links[id] = std::move(link);
      return Status::Ok();
    }();
    if (opened.ok()) continue;
    std::fprintf(stderr, "lakewatch serve: mission %s's MAVLink link was not opened again: %s\n",
                 id.c_str(), opened.message().c_str());
    unopened.reason = opened.message();
    std::lock_guard<std::mutex> lock(links_mutex);
    unopened_links[id] = std::move(unopened);
  }
}

void ApiServer::Impl::AddLinkRoutes() {
  auto link_of = [this](const std::string& id) -> Result<FieldLink*> {
    std::lock_guard<std::mutex> lock(links_mutex);
    auto it = links.find(id);
    if (it != links.end()) return it->second.get();
    if (auto u = unopened_links.find(id); u != unopened_links.end())
      return Status::NotFound("mission " + id +
                              "'s MAVLink link was not opened again when the server started: " +
                              u->second.reason + " (POST .../link connects the boats again)");
    return Status::NotFound("mission " + id + " has no MAVLink link (POST .../link starts one)");
  };
  std::vector<Route> added = {
      {"POST",
       R"(/api/v1/missions/([^/]+)/link)",
       "/api/v1/missions/{id}/link",
       "Field mode: drive the mission's boats over MAVLink: {vehicles: [{name, endpoint: "
       "udp:HOST:PORT or udpin:HOST:PORT, sensor}], horizon, replan_s, lost_after_s, "
       "on_link_loss: hold|return|keep, timeout_s, retries} (201, the link's state). Kept: "
       "a restart opens it again.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         const std::string id = PathPart(req, 1);
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         LinkSettings settings;
         LW_ASSIGN_OR_RETURN(settings, LinkSettingsFromJson(body));
         LW_RETURN_IF_ERROR(CheckLinkFits(*missions, id, settings));
         std::lock_guard<std::mutex> lock(links_mutex);
         if (links.count(id))
           return Status::Conflict("mission " + id + " has a link already (DELETE it first)");
         const std::string dir = LinkFolder(id);
         std::error_code ec;
         fs::create_directories(dir, ec);
         if (ec) return Status::IoError("the link's log folder " + dir + ": " + ec.message());
         std::unique_ptr<FieldLink> link;
         LW_ASSIGN_OR_RETURN(link, FieldLink::Start(*missions, id, settings, dir));
         // Kept before it is answered: a link the server could not open again after a restart
         // would stop driving the boats without a word.
         LW_RETURN_IF_ERROR(WriteFileAtomically(dir + kLinkSettingsFile, ToJson(settings).dump(2)));
         const json view = ToJson(link->View());
         links[id] = std::move(link);
         unopened_links.erase(id);
         SendJson(res, view, 201);
         return Status::Ok();
       },
       {201}},
      {"GET", R"(/api/v1/missions/([^/]+)/link)", "/api/v1/missions/{id}/link",
       "Field mode: the MAVLink link's state: each boat's link, heartbeat age, mode, battery, "
       "position, current and uploaded waypoints, upload and fence states, latency.",
       [link_of](const httplib::Request& req, httplib::Response& res) -> Status {
         FieldLink* link = nullptr;
         LW_ASSIGN_OR_RETURN(link, link_of(PathPart(req, 1)));
         SendJson(res, ToJson(link->View()));
         return Status::Ok();
       }},
      {"DELETE",
       R"(/api/v1/missions/([^/]+)/link)",
       "/api/v1/missions/{id}/link",
       "Field mode: stop the MAVLink link, and forget it (a restart does not open it again; the "
       "boats keep what they have; 204).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         const std::string id = PathPart(req, 1);
         std::unique_ptr<FieldLink> ended;
         {
           std::lock_guard<std::mutex> lock(links_mutex);
           auto it = links.find(id);
           if (it == links.end() && !unopened_links.count(id))
             return Status::NotFound("mission " + id + " has no MAVLink link");
           std::error_code ec;
           if (!fs::remove(LinkFolder(id) + kLinkSettingsFile, ec) && ec)
             return Status::IoError("the link's settings " + LinkFolder(id) + kLinkSettingsFile +
                                    ": " + ec.message());
           unopened_links.erase(id);
           if (it != links.end()) {
             ended = std::move(it->second);
             links.erase(it);
           }
         }
         ended.reset();
         res.status = 204;
         return Status::Ok();
       },
       {204}},
      {"POST",
       R"(/api/v1/missions/([^/]+)/link/vehicles/([^/]+)/(upload|hold|resume))",
       "/api/v1/missions/{id}/link/vehicles/{name}/{command}",
       "Field mode: a boat's command: upload (its route again, now), hold or resume (HOLD or "
       "AUTO mode, sent on this request only; 202).",
       [link_of](const httplib::Request& req, httplib::Response& res) -> Status {
         FieldLink* link = nullptr;
         LW_ASSIGN_OR_RETURN(link, link_of(PathPart(req, 1)));
         LW_RETURN_IF_ERROR(link->Command(PathPart(req, 2), PathPart(req, 3)));
         SendJson(res, ToJson(link->View()), 202);
         return Status::Ok();
       },
       {202}},
      {"GET", R"(/api/v1/missions/([^/]+)/link/vehicles/([^/]+)/tlog)",
       "/api/v1/missions/{id}/link/vehicles/{name}/tlog",
       "Field mode: every MAVLink packet to and from the boat with its time, as a .tlog "
       "(QGroundControl, Mission Planner and MAVProxy read it).",
       [link_of](const httplib::Request& req, httplib::Response& res) -> Status {
         FieldLink* link = nullptr;
         LW_ASSIGN_OR_RETURN(link, link_of(PathPart(req, 1)));
         const std::string path = link->TlogPath(PathPart(req, 2));
         if (path.empty())
           return Status::NotFound("vehicle " + PathPart(req, 2) + ": not on this mission's link");
         res.set_header("Content-Disposition", "attachment; filename=\"" + PathPart(req, 1) + "-" +
                                                   PathPart(req, 2) + ".tlog\"");
         res.set_content(ReadWholeFile(path), "application/octet-stream");
         return Status::Ok();
       }},
      {"POST",
       R"(/api/v1/missions/([^/]+)/readings\.tlog)",
       "/api/v1/missions/{id}/readings.tlog",
       "Field mode: a boat's .tlog (the body, as the link or QGroundControl wrote it) replayed "
       "into the mission: its sensor's readings, each where the boat last reported itself, "
       "posted for vehicle=NAME; the readings' report, with the log's records and readings.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         const std::string vehicle = req.get_param_value("vehicle");
         if (vehicle.empty())
           return Status::InvalidArgument("vehicle: name the mission's vehicle the log is of");
         const std::string sensor =
             req.has_param("sensor") ? req.get_param_value("sensor") : LinkVehicleSpec{}.sensor;
         if (sensor.empty() || sensor.size() > 10)
           return Status::InvalidArgument("sensor: a NAMED_VALUE_FLOAT name of 1 to 10 characters");
         TlogReplay replay;
         LW_ASSIGN_OR_RETURN(replay, ReplayTlog(req.body, sensor));
         if (replay.readings.empty())
           return Status::InvalidArgument("tlog: " + std::to_string(replay.records) +
                                          " records, no " + sensor +
                                          " reading after a position in them");
         json readings = json::array();
         const size_t found = replay.readings.size();
         AppendReadings(vehicle, std::move(replay.readings), &readings);
         ReadingsReport report;
         LW_ASSIGN_OR_RETURN(
             report,
             missions->AddReadings(PathPart(req, 1), json{{"readings", readings}}.dump(), false));
         json out = ToJson(report);
         out["records"] = replay.records;
         out["readings_found"] = found;
         if (!replay.torn.empty()) out["torn"] = replay.torn;
         SendJson(res, out);
         return Status::Ok();
       },
       {200},
       {{"vehicle", "the mission's vehicle the log is of"},
        {"sensor", "the NAMED_VALUE_FLOAT name of its readings (CONC)"}}},
  };
  for (Route& r : added) routes.push_back(std::move(r));
}

}  // namespace lakewatch
