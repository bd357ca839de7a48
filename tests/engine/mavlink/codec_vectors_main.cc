// The field link's codec (engine/mavlink) as a peer for an independent MAVLink
// implementation to check (tests/engine/mavlink/codec_crosscheck.mjs, node-mavlink):
//   codec_vectors encode   every message the link sends or receives, twice (every field set,
//                          and with trailing zero fields that the frame truncates), one JSON
//                          line each: {message, id, sequence, fields, hex}
//   codec_vectors decode   frames in hex on stdin, one a line: each as {message, fields}, or
//                          {error} when it does not parse
// Field names are the MAVLink definitions' (common.xml), so the peer maps them by name.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mavlink/frame.h"
#include "mavlink/messages.h"

namespace lakewatch::mavlink {
namespace {

using json = nlohmann::json;

// One message's fields, by their MAVLink names.
json Fields(const Heartbeat& m) {
  return {{"custom_mode", m.custom_mode},     {"type", m.type},
          {"autopilot", m.autopilot},         {"base_mode", m.base_mode},
          {"system_status", m.system_status}, {"mavlink_version", m.mavlink_version}};
}
json Fields(const SysStatus& m) {
  return {{"voltage_battery", m.voltage_battery_mv},
          {"current_battery", m.current_battery_ca},
          {"battery_remaining", m.battery_remaining}};
}
json Fields(const GlobalPositionInt& m) {
  return {{"time_boot_ms", m.time_boot_ms},
          {"lat", m.lat},
          {"lon", m.lon},
          {"alt", m.alt},
          {"relative_alt", m.relative_alt},
          {"vx", m.vx},
          {"vy", m.vy},
          {"vz", m.vz},
          {"hdg", m.hdg}};
}
template <typename M>  // MISSION_REQUEST and MISSION_REQUEST_INT share their fields
json SeqTargetFields(const M& m) {
  return {{"seq", m.seq},
          {"target_system", m.target_system},
          {"target_component", m.target_component},
          {"mission_type", m.mission_type}};
}
json Fields(const MissionRequest& m) { return SeqTargetFields(m); }
json Fields(const MissionRequestInt& m) { return SeqTargetFields(m); }
json Fields(const MissionCurrent& m) {
  return {{"seq", m.seq},
          {"total", m.total},
          {"mission_state", m.mission_state},
          {"mission_mode", m.mission_mode},
          {"mission_id", m.mission_id},
          {"fence_id", m.fence_id},
          {"rally_points_id", m.rally_points_id}};
}
template <typename M>  // MISSION_REQUEST_LIST and MISSION_CLEAR_ALL share their fields
json TargetFields(const M& m) {
  return {{"target_system", m.target_system},
          {"target_component", m.target_component},
          {"mission_type", m.mission_type}};
}
json Fields(const MissionRequestList& m) { return TargetFields(m); }
json Fields(const MissionClearAll& m) { return TargetFields(m); }
json Fields(const MissionCount& m) {
  return {{"count", m.count},
          {"target_system", m.target_system},
          {"target_component", m.target_component},
          {"mission_type", m.mission_type},
          {"opaque_id", m.opaque_id}};
}
json Fields(const MissionItemReached& m) { return {{"seq", m.seq}}; }
json Fields(const MissionAck& m) {
  return {{"target_system", m.target_system},
          {"target_component", m.target_component},
          {"type", m.type},
          {"mission_type", m.mission_type},
          {"opaque_id", m.opaque_id}};
}
json Fields(const MissionItemInt& m) {
  return {{"param1", m.param1},
          {"param2", m.param2},
          {"param3", m.param3},
          {"param4", m.param4},
          {"x", m.x},
          {"y", m.y},
          {"z", m.z},
          {"seq", m.seq},
          {"command", m.command},
          {"target_system", m.target_system},
          {"target_component", m.target_component},
          {"frame", m.frame},
          {"current", m.current},
          {"autocontinue", m.autocontinue},
          {"mission_type", m.mission_type}};
}
json Fields(const CommandLong& m) {
  json j = {{"command", m.command},
            {"target_system", m.target_system},
            {"target_component", m.target_component},
            {"confirmation", m.confirmation}};
  for (int k = 0; k < 7; ++k) j["param" + std::to_string(k + 1)] = m.param[k];
  return j;
}
json Fields(const CommandAck& m) {
  return {{"command", m.command},
          {"result", m.result},
          {"progress", m.progress},
          {"result_param2", m.result_param2},
          {"target_system", m.target_system},
          {"target_component", m.target_component}};
}
json Fields(const NamedValueFloat& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"name", m.name}, {"value", m.value}};
}

// Each message twice: every field set (odd values, negatives, fractions a float holds
// exactly), then with its last fields zero, which the frame cuts.
struct Vectors {
  std::vector<json> lines;
  uint8_t sequence = 0;
  template <typename M>
  void Add(const M& m) {
    Frame f;
    f.sequence = sequence++;
    f.system = 7;
    f.component = 190;
    f.message_id = M::kId;
    f.payload = Pack(m);
    const std::vector<uint8_t> bytes = EncodeFrame(f, M::kCrcExtra);
    std::string hex;
    char two[3];
    for (uint8_t b : bytes) {
      std::snprintf(two, sizeof two, "%02x", b);
      hex += two;
    }
    lines.push_back({{"message", MessageName(M::kId)},
                     {"id", M::kId},
                     {"sequence", f.sequence},
                     {"system", f.system},
                     {"component", f.component},
                     {"fields", Fields(m)},
                     {"hex", hex}});
  }
};

std::vector<json> AllVectors() {
  Vectors v;
  {
    Heartbeat m;
    m.custom_mode = 10;
    m.type = 11;
    m.autopilot = 3;
    m.base_mode = 129;
    m.system_status = 4;
    m.mavlink_version = 3;
    v.Add(m);
  }
  {
    Heartbeat m;
    m.custom_mode = 4;
    m.type = 6;
    m.autopilot = 8;
    m.base_mode = 0;
    m.system_status = 0;
    m.mavlink_version = 0;
    v.Add(m);
  }
  {
    SysStatus m;
    m.voltage_battery_mv = 12345;
    m.current_battery_ca = -450;
    m.battery_remaining = 87;
    v.Add(m);
  }
  {
    SysStatus m;
    m.voltage_battery_mv = 0;
    m.current_battery_ca = 0;
    m.battery_remaining = 0;
    v.Add(m);
  }
  {
    GlobalPositionInt m;
    m.time_boot_ms = 4000000123u;
    m.lat = -253171234;
    m.lon = -571652345;
    m.alt = 64000;
    m.relative_alt = -120;
    m.vx = -321;
    m.vy = 456;
    m.vz = -7;
    m.hdg = 35999;
    v.Add(m);
  }
  {
    GlobalPositionInt m;
    m.time_boot_ms = 1500;
    m.lat = 1;
    m.lon = 0;
    m.alt = 0;
    m.relative_alt = 0;
    m.vx = 0;
    m.vy = 0;
    m.vz = 0;
    m.hdg = 0;
    v.Add(m);
  }
  {
    MissionRequest m;
    m.seq = 513;
    m.target_system = 255;
    m.target_component = 190;
    m.mission_type = 1;
    v.Add(m);
  }
  {
    MissionRequest m;
    m.seq = 3;
    m.target_system = 0;
    m.target_component = 0;
    m.mission_type = 0;
    v.Add(m);
  }
  {
    MissionCurrent m;
    m.seq = 7;
    m.total = 12;
    m.mission_state = 3;
    m.mission_mode = 1;
    m.mission_id = 0xA1B2C3D4u;
    m.fence_id = 77;
    m.rally_points_id = 65537;
    v.Add(m);
  }
  {
    MissionCurrent m;
    m.seq = 2;
    m.total = 9;
    m.mission_state = 0;
    m.mission_mode = 0;
    m.mission_id = 0;
    m.fence_id = 0;
    m.rally_points_id = 0;
    v.Add(m);
  }
  {
    MissionRequestList m;
    m.target_system = 1;
    m.target_component = 1;
    m.mission_type = 1;
    v.Add(m);
  }
  {
    MissionRequestList m;
    m.target_system = 1;
    m.target_component = 0;
    m.mission_type = 0;
    v.Add(m);
  }
  {
    MissionCount m;
    m.count = 301;
    m.target_system = 2;
    m.target_component = 1;
    m.mission_type = 1;
    m.opaque_id = 0xDEADBEEFu;
    v.Add(m);
  }
  {
    MissionCount m;
    m.count = 5;
    m.target_system = 2;
    m.target_component = 1;
    m.mission_type = 0;
    m.opaque_id = 0;
    v.Add(m);
  }
  {
    MissionClearAll m;
    m.target_system = 3;
    m.target_component = 1;
    m.mission_type = 1;
    v.Add(m);
  }
  {
    MissionClearAll m;
    m.target_system = 3;
    m.target_component = 0;
    m.mission_type = 0;
    v.Add(m);
  }
  {
    MissionItemReached m;
    m.seq = 65535;
    v.Add(m);
  }
  {
    MissionItemReached m;
    m.seq = 0;
    v.Add(m);
  }
  {
    MissionAck m;
    m.target_system = 255;
    m.target_component = 190;
    m.type = 13;
    m.mission_type = 1;
    m.opaque_id = 42;
    v.Add(m);
  }
  {
    MissionAck m;
    m.target_system = 255;
    m.target_component = 190;
    m.type = 0;
    m.mission_type = 0;
    m.opaque_id = 0;
    v.Add(m);
  }
  {
    MissionRequestInt m;
    m.seq = 1027;
    m.target_system = 255;
    m.target_component = 190;
    m.mission_type = 1;
    v.Add(m);
  }
  {
    MissionRequestInt m;
    m.seq = 1;
    m.target_system = 0;
    m.target_component = 0;
    m.mission_type = 0;
    v.Add(m);
  }
  {
    MissionItemInt m;
    m.param1 = 0.5f;
    m.param2 = -2.25f;
    m.param3 = 3.0f;
    m.param4 = -1e-3f;
    m.x = -253171234;
    m.y = -571652345;
    m.z = 12.5f;
    m.seq = 9;
    m.command = 5001;
    m.target_system = 1;
    m.target_component = 1;
    m.frame = 6;
    m.current = 1;
    m.autocontinue = 1;
    m.mission_type = 1;
    v.Add(m);
  }
  {
    MissionItemInt m;
    m.param1 = 0;
    m.param2 = 0;
    m.param3 = 0;
    m.param4 = 0;
    m.x = 10;
    m.y = 20;
    m.z = 0;
    m.seq = 1;
    m.command = 16;
    m.target_system = 1;
    m.target_component = 1;
    m.frame = 0;
    m.current = 0;
    m.autocontinue = 0;
    m.mission_type = 0;
    v.Add(m);
  }
  {
    CommandLong m;
    m.param[0] = 1;
    m.param[1] = 10;
    m.param[2] = -3.5f;
    m.param[3] = 4;
    m.param[4] = 5.25f;
    m.param[5] = -6;
    m.param[6] = 7.75f;
    m.command = 176;
    m.target_system = 1;
    m.target_component = 1;
    m.confirmation = 2;
    v.Add(m);
  }
  {
    CommandLong m;
    m.param[0] = 1;
    m.param[1] = 4;
    m.param[2] = 0;
    m.param[3] = 0;
    m.param[4] = 0;
    m.param[5] = 0;
    m.param[6] = 0;
    m.command = 176;
    m.target_system = 1;
    m.target_component = 0;
    m.confirmation = 0;
    v.Add(m);
  }
  {
    CommandAck m;
    m.command = 176;
    m.result = 4;
    m.progress = 50;
    m.result_param2 = -9;
    m.target_system = 255;
    m.target_component = 190;
    v.Add(m);
  }
  {
    CommandAck m;
    m.command = 176;
    m.result = 0;
    m.progress = 0;
    m.result_param2 = 0;
    m.target_system = 0;
    m.target_component = 0;
    v.Add(m);
  }
  {
    NamedValueFloat m;
    m.time_boot_ms = 98765;
    m.value = -0.375f;
    m.name = "CONCENTRAT";
    v.Add(m);
  }
  {
    NamedValueFloat m;
    m.time_boot_ms = 5;
    m.value = 0;
    m.name = "ph";
    v.Add(m);
  }
  return v.lines;
}

// A frame's message as JSON, or an error in words.
template <typename M>
bool Decode(const Frame& f, json* out) {
  M m;
  if (f.message_id != M::kId) return false;
  if (!Unpack(f, &m))
    *out = {{"error", MessageName(M::kId) + ": the payload does not unpack"}};
  else
    *out = {{"message", MessageName(M::kId)},
            {"sequence", f.sequence},
            {"system", f.system},
            {"component", f.component},
            {"fields", Fields(m)}};
  return true;
}

json DecodeLine(const std::string& hex) {
  std::vector<uint8_t> bytes;
  for (size_t k = 0; k + 1 < hex.size(); k += 2)
    bytes.push_back(static_cast<uint8_t>(std::stoi(hex.substr(k, 2), nullptr, 16)));
  FrameParser parser;
  std::vector<Frame> frames;
  parser.Feed(bytes.data(), bytes.size(), &frames);
  if (frames.size() != 1)
    return {{"error", "expected one frame, parsed " + std::to_string(frames.size()) + " (" +
                          std::to_string(parser.counts().bad_checksum) + " with a bad checksum)"}};
  const Frame& f = frames[0];
  json out;
  if (Decode<Heartbeat>(f, &out) || Decode<SysStatus>(f, &out) ||
      Decode<GlobalPositionInt>(f, &out) || Decode<MissionRequest>(f, &out) ||
      Decode<MissionCurrent>(f, &out) || Decode<MissionRequestList>(f, &out) ||
      Decode<MissionCount>(f, &out) || Decode<MissionClearAll>(f, &out) ||
      Decode<MissionItemReached>(f, &out) || Decode<MissionAck>(f, &out) ||
      Decode<MissionRequestInt>(f, &out) || Decode<MissionItemInt>(f, &out) ||
      Decode<CommandLong>(f, &out) || Decode<CommandAck>(f, &out) ||
      Decode<NamedValueFloat>(f, &out))
    return out;
  return {{"error", "message id " + std::to_string(f.message_id) + " is not the link's"}};
}

}  // namespace
}  // namespace lakewatch::mavlink

int main(int argc, char** argv) {
  using namespace lakewatch::mavlink;
  const std::string mode = argc == 2 ? argv[1] : "";
  if (mode == "encode") {
    for (const nlohmann::json& line : AllVectors()) std::cout << line.dump() << "\n";
    return 0;
  }
  if (mode == "decode") {
    std::string line;
    while (std::getline(std::cin, line))
      if (!line.empty()) std::cout << DecodeLine(line).dump() << "\n";
    return 0;
  }
  std::cerr << "usage: codec_vectors encode | decode (hex frames on stdin, one a line)\n";
  return 2;
}
