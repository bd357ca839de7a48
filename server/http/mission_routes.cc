// The mission routes: create, step, run, stop, frames, exports, field readings and plans.
#include <filesystem>
#include <fstream>

#include "api/api_json.h"
#include "common/identifier.h"
#include "common/service_support.h"
#include "common/tar_archive.h"
#include "core/json_reader.h"
#include "http/api_server_impl.h"
#include "link/link_json.h"
#include "render/episode_frame.h"
#include "render/figure_export.h"
#include "render/image.h"
#include "render/map_renderer.h"
#include "render/offscreen_context.h"

namespace lakewatch {

using nlohmann::json;

namespace {

// A frame as the format asked: a PNG (OSMesa), an SVG of the same drawing, or the layer's
// cells as CSV. A renderer that cannot start is the server's trouble (503), not the asker's.
Result<std::string> DrawFrame(const EpisodeFrame& frame, const std::string& format, int width,
                              int height, RenderBudget& budget) {
  if (format == "csv") return FrameCsv(frame.snapshot);
  if (format == "svg") {
    Result<std::string> svg = FrameSvg(frame.snapshot, frame.text, width, height);
    if (!svg.ok()) return Status::Internal(svg.message());
    return svg;
  }
  Result<RenderBudget::Grant> drawing = budget.Take(static_cast<int64_t>(width) * height);
  if (!drawing.ok()) return drawing.status();
  Result<OffscreenContext*> context = OffscreenContext::ForThisThread();
  if (!context.ok())
    return Status::Unavailable(context.message()).WithReason("renderer_unavailable");
  Result<Image> image = RenderFrame(*context.value(), frame.snapshot, frame.text, width, height);
  // The thread keeps a dashboard-sized target (760 x 1160 is 3.5 MB), never a large one.
  context.value()->ReleaseIfLarger(size_t{16} << 20);
  if (!image.ok()) return Status::Internal(image.message());
  Result<std::string> encoded = EncodePng(image.value());
  if (!encoded.ok()) return Status::Internal(encoded.message());
  return encoded;
}

}  // namespace

void ApiServer::Impl::AddMissionRoutes() {
  const std::vector<Route> added = {
      {"POST",
       "/api/v1/missions",
       "/api/v1/missions",
       "Create a mission: map, planner, sds, seed, episode, policy, epsilon, config overrides, "
       "submission_id; and its labels: name, tags, notes.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         // Its name, tags and notes are labels, never part of its spec.
         json labels = json::object();
         if (body.is_object())
           for (const char* key : {"name", "tags", "notes"})
             if (body.contains(key)) {
               labels[key] = body[key];
               body.erase(key);
             }
         RunLabelsEdit edit;
         LW_ASSIGN_OR_RETURN(edit, ReadRunLabelsEdit(labels));
         MissionSpec spec;
         LW_ASSIGN_OR_RETURN(spec, ParseMissionSpec(body));
         bool created = false;
         MissionView m;
         LW_ASSIGN_OR_RETURN(m, missions->Create(spec, &created,
                                                 {edit.name.value_or(""),
                                                  edit.tags.value_or(std::vector<std::string>{}),
                                                  edit.notes.value_or(""), false}));
         SendJson(res, ToJson(m), created ? 201 : 200);
         return Status::Ok();
       },
       {201, 200}},
      {"GET",
       "/api/v1/missions",
       "/api/v1/missions",
       "List missions, a page at a time: in creation order or sorted by a column, filtered, "
       "searched; with how many pass the filters (total).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         ListQuery query;
         LW_ASSIGN_OR_RETURN(query, ReadListQuery(req, MissionService::Columns()));
         CountedPage<MissionSummary> page;
         LW_ASSIGN_OR_RETURN(page, missions->List(query));
         SendJson(res, ToJson(page));
         return Status::Ok();
       },
       {200},
       ListQueryParameters(MissionService::Columns())},
      {"PATCH", R"(/api/v1/missions/([^/]+))", "/api/v1/missions/{id}",
       "Label a mission: {\"name\"?, \"tags\"?: [...], \"notes\"?, \"archived\"?}; answers its "
       "row of the list.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         RunLabelsEdit edit;
         LW_ASSIGN_OR_RETURN(edit, ReadRunLabelsEdit(body));
         MissionSummary row;
         LW_ASSIGN_OR_RETURN(row, missions->Label(PathPart(req, 1), edit));
         SendJson(res, ToJson(row));
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/missions/([^/]+))", "/api/v1/missions/{id}",
       "A mission's state: agents, current step, metrics; link: whether a field mission's "
       "boats are on a MAVLink link (GET .../link).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         MissionView m;
         LW_ASSIGN_OR_RETURN(m, missions->State(PathPart(req, 1)));
         json view = ToJson(m);
         {
           std::lock_guard<std::mutex> lock(links_mutex);
           view["link"] = links.count(m.id) > 0;
           if (auto u = unopened_links.find(m.id); u != unopened_links.end()) {
             view["link_unopened"] = {{"reason", u->second.reason}};
             if (u->second.settings)
               view["link_unopened"]["settings"] = ToJson(*u->second.settings);
           }
         }
         SendJson(res, view);
         return Status::Ok();
       }},
      {"DELETE",
       R"(/api/v1/missions/([^/]+))",
       "/api/v1/missions/{id}",
       "Delete a mission (409 while it runs or drives boats over MAVLink).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         const std::string id = PathPart(req, 1);
         // Its link's thread posts into it, and the boats would be left mid-route unsaid.
         std::lock_guard<std::mutex> lock(links_mutex);
         if (links.count(id))
           return Status::Conflict("mission " + id +
                                   " drives boats over MAVLink: stop its link first (DELETE "
                                   ".../link)");
         LW_RETURN_IF_ERROR(missions->Delete(id));
         unopened_links.erase(id);
         std::error_code ec;
         std::filesystem::remove_all(LinkFolder(id), ec);  // its .tlogs: the mission's own
         res.status = 204;
         return Status::Ok();
       },
       {204}},
      {"POST", R"(/api/v1/missions/([^/]+)/step)", "/api/v1/missions/{id}/step",
       "Advance the mission one fleet step; returns the step.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         MissionStep step;
         LW_ASSIGN_OR_RETURN(step, missions->Step(PathPart(req, 1)));
         SendJson(res, ToJson(step));
         return Status::Ok();
       }},
      {"POST",
       R"(/api/v1/missions/([^/]+)/run)",
       "/api/v1/missions/{id}/run",
       "Run the mission to its end in the background (202); step_delay_ms paces it.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         JsonReader reader(body, "");
         int delay = 0;
         LW_RETURN_IF_ERROR(reader.ExpectObject());
         LW_RETURN_IF_ERROR(reader.Integer("step_delay_ms", delay, -1000000, 1000000));
         LW_RETURN_IF_ERROR(reader.RejectUnknown());
         MissionView m;
         LW_ASSIGN_OR_RETURN(m, missions->Run(PathPart(req, 1), delay));
         SendJson(res, ToJson(m), 202);
         return Status::Ok();
       },
       {202}},
      {"POST",
       R"(/api/v1/missions/([^/]+)/stop)",
       "/api/v1/missions/{id}/stop",
       "Stop a running mission after the step in progress (202; 409 when it is not running); "
       "it keeps its steps and may run again.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         MissionView m;
         LW_ASSIGN_OR_RETURN(m, missions->Stop(PathPart(req, 1)));
         SendJson(res, ToJson(m), 202);
         return Status::Ok();
       },
       {202}},
      {"GET", R"(/api/v1/missions/([^/]+)/steps)", "/api/v1/missions/{id}/steps",
       "Per-step records (positions, actions, readings, rewards, metrics); from, to.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         int from = 0, to = 0;
         LW_ASSIGN_OR_RETURN(from, IntParam(req, "from", 0, 0, 100000));
         LW_ASSIGN_OR_RETURN(to, IntParam(req, "to", 100000, 0, 100000));
         if (to < from)
           return Status::InvalidArgument("to: " + std::to_string(to) + " is before from (" +
                                          std::to_string(from) + ")");
         std::vector<MissionStep> steps;
         LW_ASSIGN_OR_RETURN(steps, missions->Steps(PathPart(req, 1), from, to));
         json items = json::array();
         for (const MissionStep& step : steps) items.push_back(ToJson(step));
         SendJson(res, {{"items", items}});
         return Status::Ok();
       }},
      {"GET",
       R"(/api/v1/missions/([^/]+)/frames/([0-9]{1,6})/([a-z,+]{1,40})\.(png|svg|csv))",
       "/api/v1/missions/{id}/frames/{step}/{layer}.{format}",
       "A layer at a step (truth, mean, uncertainty, knowledge, redundancy, trajectories, or "
       "L+trajectories); format png (rendered) or svg (the same drawing), both size=WxH, or "
       "csv (its cells' values: row, col, water, value).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         std::shared_ptr<Mission> m;
         LW_ASSIGN_OR_RETURN(m, missions->Get(PathPart(req, 1)));
         int width = 380, height = 580;
         if (req.has_param("size")) {
           const std::string size = req.get_param_value("size");
           // Exactly WxH: one 'x' between two runs of at most 4 digits ("64x64x64" is refused).
           const size_t x = size.find('x');
           const bool shaped = x != std::string::npos && x > 0 && x <= 4 &&
                               size.size() - x - 1 >= 1 && size.size() - x - 1 <= 4 &&
                               size.find_first_not_of("0123456789x") == std::string::npos &&
                               size.find('x', x + 1) == std::string::npos;
           if (!shaped || std::sscanf(size.c_str(), "%dx%d", &width, &height) != 2 || width < 64 ||
               height < 64 || width > 4096 || height > 4096)
             return Status::InvalidArgument("size: expected WxH, each in [64, 4096]");
         }
         std::string layer = PathPart(req, 3);
         for (char& c : layer)
           if (c == '+') c = ',';
         const Result<FrameRequest> request = ParseFrameRequest(layer);
         if (!request.ok()) return request.status().WithContext("layer");
         if (m->spec().field() && request.value().layer == FrameLayer::kTruth)
           return Status::InvalidArgument("layer: a field mission has no ground truth");
         const int t = std::stoi(PathPart(req, 2));
         // A step that can no longer change is the same image for good: an ETag that the
         // browser may keep, and a copy in memory for the next asker.
         const std::optional<std::string> recorded = m->FrameVersion(t);
         if (!recorded)
           return Status::NotFound("step " + std::to_string(t) + " is outside [0, " +
                                   std::to_string(m->State().t) + "]");
         const std::string& version = *recorded;
         const std::string format = PathPart(req, 4);
         const std::string key = std::string(LAKEWATCH_VERSION) + "/" + m->id() + "/" +
                                 std::to_string(t) + "/" + layer + "/" + std::to_string(width) +
                                 "x" + std::to_string(height) + "." + format + "/" + version;
         char etag[24];
         std::snprintf(etag, sizeof etag, "\"%016zx\"", std::hash<std::string>()(key));
         res.set_header("ETag", etag);
         res.set_header("Cache-Control",
                        version.empty() ? "public, max-age=31536000, immutable" : "no-cache");
         if (req.get_header_value("If-None-Match") == etag) {
           res.status = 304;
           return Status::Ok();
         }
         std::shared_ptr<const std::string> drawn = frames->Get(key);
         if (!drawn) {
           Result<EpisodeFrame> frame = m->Frame(t, request.value());
           if (!frame.ok())
             return frame.status().code() == StatusCode::kNotFound
                        ? frame.status()
                        : frame.status().WithContext("layer");
           Result<std::string> bytes =
               DrawFrame(frame.value(), format, width, height, render_budget);
           if (!bytes.ok()) return bytes.status();
           // Drawn from a mission that a failed save made fall back: neither kept nor sent.
           if (m->stale())
             return Status::Unavailable("mission " + m->id() +
                                        " fell back to its last saved step: ask again");
           drawn = std::make_shared<const std::string>(bytes.take());
           frames->Put(key, drawn);
         }
         if (format == "csv")
           res.set_header("Content-Disposition", "attachment; filename=\"" + m->id() + "-" +
                                                     PathPart(req, 3) + "-step" +
                                                     std::to_string(t) + ".csv\"");
         res.set_content(*drawn, format == "png"   ? "image/png"
                                 : format == "svg" ? "image/svg+xml"
                                                   : "text/csv");
         return Status::Ok();
       },
       {200, 304}},
      {"GET", R"(/api/v1/missions/([^/]+)/trajectories\.geojson)",
       "/api/v1/missions/{id}/trajectories.geojson",
       "The vehicles' paths so far as GeoJSON LineStrings (lon/lat).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         std::shared_ptr<Mission> m;
         LW_ASSIGN_OR_RETURN(m, missions->Get(PathPart(req, 1)));
         Result<json> g = m->TrajectoriesGeoJson();
         if (!g.ok()) return Status::Conflict(g.message());
         res.set_header("Content-Disposition",
                        "attachment; filename=\"" + PathPart(req, 1) + ".geojson\"");
         res.set_content(g.value().dump(), "application/geo+json");
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/plan)", "/api/v1/missions/{id}/plan",
       "One vehicle's waypoints as a QGroundControl .plan (vehicle=K; a field mission: its "
       "route, horizon=H moves, default the horizon last asked of .../next).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         int vehicle = 0;
         LW_ASSIGN_OR_RETURN(vehicle, IntParam(req, "vehicle", 0, 0, kMaxAgents - 1));
         std::optional<int> horizon;
         if (req.has_param("horizon")) {
           LW_ASSIGN_OR_RETURN(horizon, IntParam(req, "horizon", 1, 1, kMaxRouteHorizon));
         }
         std::string plan;
         LW_ASSIGN_OR_RETURN(plan, missions->VehiclePlan(PathPart(req, 1), vehicle, horizon));
         std::shared_ptr<Mission> m;
         LW_ASSIGN_OR_RETURN(m, missions->Get(PathPart(req, 1)));
         res.set_header("Content-Disposition", "attachment; filename=\"" + PathPart(req, 1) + "-" +
                                                   m->VehicleFileName(vehicle) + ".plan\"");
         res.set_content(plan, "application/json");
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/plans\.tar)", "/api/v1/missions/{id}/plans.tar",
       "The fleet's QGroundControl .plan files in one tar archive, one per vehicle named by "
       "the vehicle (a field mission: each route, horizon=H; a vehicle with no route left is "
       "said in README.txt).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         std::optional<int> horizon;
         if (req.has_param("horizon")) {
           LW_ASSIGN_OR_RETURN(horizon, IntParam(req, "horizon", 1, 1, kMaxRouteHorizon));
         }
         const std::string id = PathPart(req, 1);
         std::shared_ptr<Mission> m;
         LW_ASSIGN_OR_RETURN(m, missions->Get(id));
         std::vector<ArchiveFile> files;
         std::string skipped;
         for (int k = 0; k < m->num_vehicles(); ++k) {
           Result<std::string> plan = missions->VehiclePlan(id, k, horizon);
           if (plan.ok())
             files.push_back({m->VehicleFileName(k) + ".plan", plan.take()});
           else if (plan.status().code() == StatusCode::kConflict)
             skipped += m->VehicleFileName(k) + ": " + plan.message() + "\n";
           else
             return plan.status();
         }
         if (!skipped.empty())
           files.push_back({"README.txt", "Vehicles without a .plan here:\n" + skipped});
         res.set_header("Content-Disposition", "attachment; filename=\"" + id + "-plans.tar\"");
         res.set_content(TarArchive(files, static_cast<long long>(WallClockSeconds())),
                         "application/x-tar");
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/map\.geojson)", "/api/v1/missions/{id}/map.geojson",
       "The map at a step (step=K, default the last) as GeoJSON cells with the GP's mean and "
       "std.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         int step = 0;
         LW_ASSIGN_OR_RETURN(step, IntParam(req, "step", -1, 0, 100000));
         std::shared_ptr<Mission> m;
         LW_ASSIGN_OR_RETURN(m, missions->Get(PathPart(req, 1)));
         Result<json> g = m->MapCellsGeoJson(step);
         if (!g.ok()) return Status::Conflict(g.message());
         res.set_header("Content-Disposition",
                        "attachment; filename=\"" + PathPart(req, 1) + "-map.geojson\"");
         res.set_content(g.value().dump(), "application/geo+json");
         return Status::Ok();
       }},
      {"POST", R"(/api/v1/missions/([^/]+)/readings)", "/api/v1/missions/{id}/readings",
       "Field mode: a batch of readings {\"readings\": [{vehicle, lon, lat | cell, value, "
       "time}]} or NDJSON (one per line); each item accepted, duplicate or refused with a "
       "reason.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         const std::string type = req.get_header_value("Content-Type");
         const bool ndjson =
             type.rfind("application/x-ndjson", 0) == 0 || type.rfind("application/jsonl", 0) == 0;
         ReadingsReport report;
         LW_ASSIGN_OR_RETURN(report, missions->AddReadings(PathPart(req, 1), req.body, ndjson));
         SendJson(res, ToJson(report));
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/readings\.csv)", "/api/v1/missions/{id}/readings.csv",
       "Field mode: every accepted reading as CSV.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         std::string csv;
         LW_ASSIGN_OR_RETURN(csv, missions->ReadingsCsv(PathPart(req, 1)));
         res.set_header("Content-Disposition",
                        "attachment; filename=\"" + PathPart(req, 1) + "-readings.csv\"");
         res.set_content(csv, "text/csv");
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/missions/([^/]+)/next)", "/api/v1/missions/{id}/next",
       "Field mode: each active vehicle's next waypoint (cell, lon/lat), budget left, and "
       "its route of horizon=H moves (1 to 1000, default 1; fewer where the budget ends), "
       "planned on the mission as it is with the GP's mean standing in for readings to come.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         int horizon = 1;
         LW_ASSIGN_OR_RETURN(horizon, IntParam(req, "horizon", 1, 1, kMaxRouteHorizon));
         FieldPlan plan;
         LW_ASSIGN_OR_RETURN(plan, missions->Next(PathPart(req, 1), horizon));
         SendJson(res, ToJson(plan));
         return Status::Ok();
       }},
      {"POST",
       R"(/api/v1/missions/([^/]+)/vehicles)",
       "/api/v1/missions/{id}/vehicles",
       "Field mode: a vehicle {name, sd, start: {lon, lat} or {cell: [row, col]}} joins the "
       "mission where it is now (201, the mission); it is planned from then on and reports "
       "like the others.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         MissionView m;
         LW_ASSIGN_OR_RETURN(m, missions->AddVehicle(PathPart(req, 1), body));
         SendJson(res, ToJson(m), 201);
         return Status::Ok();
       },
       {201}},
      {"POST", R"(/api/v1/missions/([^/]+)/vehicles/([^/]+)/retire)",
       "/api/v1/missions/{id}/vehicles/{name}/retire",
       "Field mode: take a vehicle out of the mission (the plan no longer counts on it).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         MissionView m;
         LW_ASSIGN_OR_RETURN(m, missions->Retire(PathPart(req, 1), PathPart(req, 2)));
         SendJson(res, ToJson(m));
         return Status::Ok();
       }},
  };
  routes.insert(routes.end(), added.begin(), added.end());
}

}  // namespace lakewatch
