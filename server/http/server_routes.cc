// The server's own routes: health, version, sign-in, the API's description, maps, policies.
#include <filesystem>

#include "api/api_json.h"
#include "core/json_file.h"
#include "rl/policy_library.h"

// Last: it includes <httplib.h>, whose <resolv.h> `_res` macro breaks Eigen's headers.
#include "http/api_server_impl.h"
#include "missions/map_preview.h"

namespace lakewatch {

using nlohmann::json;

void ApiServer::Impl::AddServerRoutes() {
  routes = {
      {"GET", "/healthz", "/healthz", "Liveness: the server answers.",
       [](const httplib::Request&, httplib::Response& res) -> Status {
         SendJson(res, {{"status", "ok"}});
         return Status::Ok();
       }},
      {"GET", "/api/v1/version", "/api/v1/version",
       "The server's version, API level and where its streams are: the WebSocket port "
       "(websocket_tls: wss) or, with websocket_path, that path of the page's origin.",
       [this](const httplib::Request&, httplib::Response& res) -> Status {
         json version = {{"name", "lakewatch"},
                         {"version", LAKEWATCH_VERSION},
                         {"api", "v1"},
                         {"websocket_port", hub->port()},
                         {"websocket_tls", !options.tls_cert.empty()},
                         {"token_required", !options.token.empty()}};
         if (!options.ws_path.empty()) version["websocket_path"] = options.ws_path;
         if (!options.tiles_url.empty()) version["tiles"] = options.tiles_url;
         SendJson(res, version);
         return Status::Ok();
       }},
      {"POST",
       "/api/v1/session",
       "/api/v1/session",
       "Sign in: {\"token\"}; sets the session cookie that images and downloads carry (204; "
       "401 for a wrong token).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         if (!body.is_object() || !body.contains("token") || !body["token"].is_string())
           return Status::InvalidArgument("token: expected the server's token as a string");
         if (options.token.empty()) {
           res.status = 204;  // nothing to sign in to
           return Status::Ok();
         }
         if (!ConstantTimeEquals(body["token"].get<std::string>(), options.token))
           return Status::Unauthenticated("that is not this server's token");
         // A browser-session cookie (no Max-Age), sent back to this origin only, and over
         // TLS only when the page came over TLS.
         const std::string origin =
             PageOrigin([&req](const std::string& name) { return req.get_header_value(name); });
         res.set_header("Set-Cookie", std::string(kSessionCookie) + "=" + options.token +
                                          "; Path=/; HttpOnly; SameSite=Strict" +
                                          (origin.rfind("https:", 0) == 0 ? "; Secure" : ""));
         res.status = 204;
         return Status::Ok();
       },
       {204}},
      {"DELETE",
       "/api/v1/session",
       "/api/v1/session",
       "Sign out: the session cookie is cleared (204).",
       [](const httplib::Request&, httplib::Response& res) -> Status {
         res.set_header("Set-Cookie", std::string(kSessionCookie) +
                                          "=; Path=/; Max-Age=0; HttpOnly; SameSite=Strict");
         res.status = 204;
         return Status::Ok();
       },
       {204}},
      {"GET", "/api/v1/openapi.json", "/api/v1/openapi.json", "This API, described (OpenAPI 3).",
       [this](const httplib::Request&, httplib::Response& res) -> Status {
         SendJson(res, OpenApi());
         return Status::Ok();
       }},
      {"GET", "/api/v1/maps", "/api/v1/maps", "The built-in maps.",
       [this](const httplib::Request&, httplib::Response& res) -> Status {
         res.set_content(maps_json, "application/json");
         return Status::Ok();
       }},
      {"GET", R"(/api/v1/maps/([^/]+))", "/api/v1/maps/{name}",
       "One map with its grid, deployment cells and georeference.",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         auto it = map_json.find(PathPart(req, 1));
         if (it == map_json.end()) return Status::NotFound("no map \"" + PathPart(req, 1) + "\"");
         res.set_content(it->second, "application/json");
         return Status::Ok();
       }},
      {"POST", "/api/v1/maps/preview", "/api/v1/maps/preview",
       "A map before a mission is made on it: {\"map\": NAME or an upload (a GeoJSON outline "
       "and cell_size_m, or a grid), \"points\": [[lon, lat], ...]}: its size, cell size and "
       "water cells (GeoJSON squares), each point snapped to its cell (or why not: land, off "
       "the map).",
       [this](const httplib::Request& req, httplib::Response& res) -> Status {
         json body;
         LW_ASSIGN_OR_RETURN(body, ParseBody(req));
         MapPreview preview;
         LW_ASSIGN_OR_RETURN(preview, PreviewMap(body, builtin_maps));
         SendJson(res, ToJson(preview));
         return Status::Ok();
       }},
      {"GET", "/api/v1/policies", "/api/v1/policies",
       "The trained networks: bundled ones, those of finished train jobs and each point of "
       "finished sweep jobs (\"<id>/point-K\").",
       [this](const httplib::Request&, httplib::Response& res) -> Status {
         // What each network takes, and the built-in maps it can plan on ("any map" for a
         // map-agnostic one, which also plans on uploaded field maps).
         auto describe = [this](json& item, const std::string& path) {
           Result<PolicyHeader> h = ReadPolicyHeader(path);
           if (!h.ok()) return;
           std::error_code ec;
           const auto bytes = std::filesystem::file_size(path, ec);
           if (!ec) item["bytes"] = bytes;
           item["network"] = {{"architecture", h.value().architecture},
                              {"map_agnostic", h.value().map_agnostic},
                              {"input", h.value().input}};
           // The views of the grid its missions plan through (those it was trained through).
           Result<TrainedSettings> trained = ReadTrainedSettings(path);
           if (trained.ok()) item["network"]["views"] = trained.value().grid_views;
           json fits = json::array();
           for (const GridMap& m : builtin_maps)
             if (PolicyFitsMap(h.value(), path, m).ok()) fits.push_back(m.name());
           item["maps"] = fits;
         };
         json items = json::array();
         for (const PolicyInfo& p : ListPolicies()) {
           json item = {
               {"name", p.name}, {"source", "bundled"}, {"default", p.name == kBundledPolicy}};
           Result<json> config = ReadJsonFile(p.folder + "/config.json", "config");
           if (config.ok()) item["config"] = config.value();
           item["eval_csv"] = ReadWholeFile(p.folder + "/eval.csv");
           describe(item, p.policy_path);
           items.push_back(item);
         }
         std::vector<TrainedPolicy> trained;
         LW_ASSIGN_OR_RETURN(trained, jobs->TrainedPolicies());
         for (const TrainedPolicy& p : trained) {
           json item = ToJson(p);
           item["default"] = false;
           describe(item, policies->PathOf(p.name));
           items.push_back(item);
         }
         SendJson(res, {{"items", items}});
         return Status::Ok();
       }},
  };
}

}  // namespace lakewatch
