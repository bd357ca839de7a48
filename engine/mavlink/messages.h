// The MAVLink messages the field link sends and reads, typed, with their wire layout (the
// fields of the official definitions, common.xml, in the order MAVLink puts them on the wire:
// by type size, largest first, extension fields last in declared order). Pack() gives the
// whole payload (EncodeFrame cuts its trailing zeros); Unpack() reads a payload of any length
// up to the message's, as if zero-extended (MAVLink 2's truncation). docs/field-link.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mavlink/frame.h"

namespace lakewatch::mavlink {

// Enumerations of common.xml used here (the values are the protocol's).
enum MavType : uint8_t { kMavTypeGcs = 6, kMavTypeSurfaceBoat = 11, kMavTypeGroundRover = 10 };
enum MavAutopilot : uint8_t { kAutopilotInvalid = 8, kAutopilotArduPilot = 3 };
enum MavMissionType : uint8_t { kMissionTypeMission = 0, kMissionTypeFence = 1 };
enum MavMissionResult : uint8_t {
  kMissionAccepted = 0,
  kMissionError = 1,
  kMissionNoSpace = 4,
  kMissionInvalidSequence = 13,
  kMissionDenied = 14,
  kMissionOperationCancelled = 15,
};
enum MavFrameKind : uint8_t { kFrameGlobal = 0, kFrameGlobalRelativeAltInt = 6 };
enum MavCommand : uint16_t {
  kCmdNavWaypoint = 16,
  kCmdNavReturnToLaunch = 20,
  kCmdDoSetMode = 176,
  kCmdFencePolygonVertexInclusion = 5001,
  kCmdFencePolygonVertexExclusion = 5002,
};
constexpr uint8_t kModeFlagSafetyArmed = 128;
constexpr uint8_t kModeFlagCustomModeEnabled = 1;
// ArduPilot Rover's custom modes (its mode numbers).
enum RoverMode : uint32_t {
  kRoverManual = 0,
  kRoverHold = 4,
  kRoverAuto = 10,
  kRoverRtl = 11,
  kRoverGuided = 15,
};
std::string RoverModeName(uint32_t custom_mode);

struct Heartbeat {
  static constexpr uint32_t kId = 0;
  static constexpr uint8_t kCrcExtra = 50;
  static constexpr size_t kLength = 9;
  uint32_t custom_mode = 0;
  uint8_t type = 0;
  uint8_t autopilot = 0;
  uint8_t base_mode = 0;
  uint8_t system_status = 0;
  uint8_t mavlink_version = 3;
};

struct SysStatus {  // only the battery's fields are read or sent
  static constexpr uint32_t kId = 1;
  static constexpr uint8_t kCrcExtra = 124;
  static constexpr size_t kLength = 43;
  uint16_t voltage_battery_mv = 0;
  int16_t current_battery_ca = -1;
  int8_t battery_remaining = -1;  // %, -1: not known
};

struct GlobalPositionInt {
  static constexpr uint32_t kId = 33;
  static constexpr uint8_t kCrcExtra = 104;
  static constexpr size_t kLength = 28;
  uint32_t time_boot_ms = 0;
  int32_t lat = 0;  // degrees × 1e7
  int32_t lon = 0;
  int32_t alt = 0;                 // mm
  int32_t relative_alt = 0;        // mm
  int16_t vx = 0, vy = 0, vz = 0;  // cm/s
  uint16_t hdg = 0;                // centidegrees, 65535: unknown
};

struct MissionRequest {  // deprecated for MISSION_REQUEST_INT, still sent by some autopilots
  static constexpr uint32_t kId = 40;
  static constexpr uint8_t kCrcExtra = 230;
  static constexpr size_t kLength = 5;
  uint16_t seq = 0;
  uint8_t target_system = 0, target_component = 0, mission_type = 0;
};

struct MissionCurrent {
  static constexpr uint32_t kId = 42;
  static constexpr uint8_t kCrcExtra = 28;
  static constexpr size_t kLength = 18;
  uint16_t seq = 0;
  uint16_t total = 0;  // extension: items in the mission
  uint8_t mission_state = 0;
  uint8_t mission_mode = 0;
  uint32_t mission_id = 0, fence_id = 0, rally_points_id = 0;
};

struct MissionRequestList {
  static constexpr uint32_t kId = 43;
  static constexpr uint8_t kCrcExtra = 132;
  static constexpr size_t kLength = 3;
  uint8_t target_system = 0, target_component = 0, mission_type = 0;
};

struct MissionCount {
  static constexpr uint32_t kId = 44;
  static constexpr uint8_t kCrcExtra = 221;
  static constexpr size_t kLength = 9;
  uint16_t count = 0;
  uint8_t target_system = 0, target_component = 0, mission_type = 0;
  uint32_t opaque_id = 0;
};

struct MissionClearAll {
  static constexpr uint32_t kId = 45;
  static constexpr uint8_t kCrcExtra = 232;
  static constexpr size_t kLength = 3;
  uint8_t target_system = 0, target_component = 0, mission_type = 0;
};

struct MissionItemReached {
  static constexpr uint32_t kId = 46;
  static constexpr uint8_t kCrcExtra = 11;
  static constexpr size_t kLength = 2;
  uint16_t seq = 0;
};

struct MissionAck {
  static constexpr uint32_t kId = 47;
  static constexpr uint8_t kCrcExtra = 153;
  static constexpr size_t kLength = 8;
  uint8_t target_system = 0, target_component = 0;
  uint8_t type = 0;  // MavMissionResult
  uint8_t mission_type = 0;
  uint32_t opaque_id = 0;
};

struct MissionRequestInt {
  static constexpr uint32_t kId = 51;
  static constexpr uint8_t kCrcExtra = 196;
  static constexpr size_t kLength = 5;
  uint16_t seq = 0;
  uint8_t target_system = 0, target_component = 0, mission_type = 0;
};

struct MissionItemInt {
  static constexpr uint32_t kId = 73;
  static constexpr uint8_t kCrcExtra = 38;
  static constexpr size_t kLength = 38;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0;
  int32_t x = 0;  // latitude × 1e7
  int32_t y = 0;  // longitude × 1e7
  float z = 0;
  uint16_t seq = 0;
  uint16_t command = 0;
  uint8_t target_system = 0, target_component = 0;
  uint8_t frame = 0;
  uint8_t current = 0;
  uint8_t autocontinue = 1;
  uint8_t mission_type = 0;
};

struct CommandLong {
  static constexpr uint32_t kId = 76;
  static constexpr uint8_t kCrcExtra = 152;
  static constexpr size_t kLength = 33;
  float param[7] = {0, 0, 0, 0, 0, 0, 0};
  uint16_t command = 0;
  uint8_t target_system = 0, target_component = 0;
  uint8_t confirmation = 0;
};

struct CommandAck {
  static constexpr uint32_t kId = 77;
  static constexpr uint8_t kCrcExtra = 143;
  static constexpr size_t kLength = 10;
  uint16_t command = 0;
  uint8_t result = 0;  // MAV_RESULT: 0 accepted
  uint8_t progress = 0;
  int32_t result_param2 = 0;
  uint8_t target_system = 0, target_component = 0;
};

struct NamedValueFloat {
  static constexpr uint32_t kId = 251;
  static constexpr uint8_t kCrcExtra = 170;
  static constexpr size_t kLength = 18;
  uint32_t time_boot_ms = 0;
  float value = 0;
  std::string name;  // at most 10 characters (not NUL-terminated when all 10 are used)
};

// The payload of each message (full length; EncodeFrame truncates it).
std::vector<uint8_t> Pack(const Heartbeat& m);
std::vector<uint8_t> Pack(const SysStatus& m);
std::vector<uint8_t> Pack(const GlobalPositionInt& m);
std::vector<uint8_t> Pack(const MissionRequest& m);
std::vector<uint8_t> Pack(const MissionCurrent& m);
std::vector<uint8_t> Pack(const MissionRequestList& m);
std::vector<uint8_t> Pack(const MissionCount& m);
std::vector<uint8_t> Pack(const MissionClearAll& m);
std::vector<uint8_t> Pack(const MissionItemReached& m);
std::vector<uint8_t> Pack(const MissionAck& m);
std::vector<uint8_t> Pack(const MissionRequestInt& m);
std::vector<uint8_t> Pack(const MissionItemInt& m);
std::vector<uint8_t> Pack(const CommandLong& m);
std::vector<uint8_t> Pack(const CommandAck& m);
std::vector<uint8_t> Pack(const NamedValueFloat& m);

// False when the frame is another message or its payload is longer than the message's.
bool Unpack(const Frame& f, Heartbeat* m);
bool Unpack(const Frame& f, SysStatus* m);
bool Unpack(const Frame& f, GlobalPositionInt* m);
bool Unpack(const Frame& f, MissionRequest* m);
bool Unpack(const Frame& f, MissionCurrent* m);
bool Unpack(const Frame& f, MissionRequestList* m);
bool Unpack(const Frame& f, MissionCount* m);
bool Unpack(const Frame& f, MissionClearAll* m);
bool Unpack(const Frame& f, MissionItemReached* m);
bool Unpack(const Frame& f, MissionAck* m);
bool Unpack(const Frame& f, MissionRequestInt* m);
bool Unpack(const Frame& f, MissionItemInt* m);
bool Unpack(const Frame& f, CommandLong* m);
bool Unpack(const Frame& f, CommandAck* m);
bool Unpack(const Frame& f, NamedValueFloat* m);

// A message's frame from this system and component, with the next sequence number.
class Sender {
 public:
  Sender(uint8_t system, uint8_t component) : system_(system), component_(component) {}
  template <typename Message>
  std::vector<uint8_t> Encode(const Message& m) {
    Frame f;
    f.sequence = sequence_++;
    f.system = system_;
    f.component = component_;
    f.message_id = Message::kId;
    f.payload = Pack(m);
    return EncodeFrame(f, Message::kCrcExtra);
  }

 private:
  uint8_t system_, component_;
  uint8_t sequence_ = 0;
};

// The name of a known message ("HEARTBEAT"), or "#<id>".
std::string MessageName(uint32_t message_id);

}  // namespace lakewatch::mavlink
