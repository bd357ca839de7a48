#include "mavlink/messages.h"

#include <algorithm>
#include <cstring>
#include <type_traits>

namespace lakewatch::mavlink {
namespace {

// Little-endian fields in wire order, into a payload of the message's full length.
class Writer {
 public:
  explicit Writer(size_t length) : bytes_(length, 0) {}
  template <typename T>
  Writer& Put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));  // the hosts we build for are little-endian
    for (size_t i = 0; i < sizeof(T); ++i) bytes_[at_ + i] = raw[i];
    at_ += sizeof(T);
    return *this;
  }
  Writer& Chars(const std::string& s, size_t n) {
    for (size_t i = 0; i < n && i < s.size(); ++i) bytes_[at_ + i] = static_cast<uint8_t>(s[i]);
    at_ += n;
    return *this;
  }
  std::vector<uint8_t> Done() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
  size_t at_ = 0;
};

// Reads fields from a payload as if it were zero-extended to `length` (MAVLink 2 cuts
// trailing zeros on the wire).
class Reader {
 public:
  Reader(const std::vector<uint8_t>& payload, size_t length) : bytes_(length, 0) {
    // An empty payload's data() may be null, which memcpy may not be given even for 0 bytes.
    std::copy_n(payload.begin(), std::min(payload.size(), length), bytes_.begin());
  }
  template <typename T>
  Reader& Get(T* value) {
    std::memcpy(value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return *this;
  }
  Reader& Chars(std::string* s, size_t n) {
    const char* begin = reinterpret_cast<const char*>(bytes_.data() + at_);
    *s = std::string(begin, strnlen(begin, n));
    at_ += n;
    return *this;
  }

 private:
  std::vector<uint8_t> bytes_;
  size_t at_ = 0;
};

template <typename Message>
bool Fits(const Frame& f) {
  return f.message_id == Message::kId && f.payload.size() <= Message::kLength;
}

}  // namespace

std::string RoverModeName(uint32_t custom_mode) {
  switch (custom_mode) {
    case kRoverManual:
      return "MANUAL";
    case 1:
      return "ACRO";
    case 3:
      return "STEERING";
    case kRoverHold:
      return "HOLD";
    case 5:
      return "LOITER";
    case 6:
      return "FOLLOW";
    case 7:
      return "SIMPLE";
    case 8:
      return "DOCK";
    case 9:
      return "CIRCLE";
    case kRoverAuto:
      return "AUTO";
    case kRoverRtl:
      return "RTL";
    case 12:
      return "SMART_RTL";
    case kRoverGuided:
      return "GUIDED";
    case 16:
      return "INITIALISING";
    default:
      return "mode " + std::to_string(custom_mode);
  }
}

std::vector<uint8_t> Pack(const Heartbeat& m) {
  return Writer(Heartbeat::kLength)
      .Put(m.custom_mode)
      .Put(m.type)
      .Put(m.autopilot)
      .Put(m.base_mode)
      .Put(m.system_status)
      .Put(m.mavlink_version)
      .Done();
}
bool Unpack(const Frame& f, Heartbeat* m) {
  if (!Fits<Heartbeat>(f)) return false;
  Reader(f.payload, Heartbeat::kLength)
      .Get(&m->custom_mode)
      .Get(&m->type)
      .Get(&m->autopilot)
      .Get(&m->base_mode)
      .Get(&m->system_status)
      .Get(&m->mavlink_version);
  return true;
}

// SYS_STATUS: three uint32 sensor masks, load, voltage, current, drop rate, five error
// counters, battery remaining, then three uint32 extensions.
std::vector<uint8_t> Pack(const SysStatus& m) {
  return Writer(SysStatus::kLength)
      .Put(uint32_t{0})
      .Put(uint32_t{0})
      .Put(uint32_t{0})
      .Put(uint16_t{0})
      .Put(m.voltage_battery_mv)
      .Put(m.current_battery_ca)
      .Put(uint16_t{0})
      .Put(uint16_t{0})
      .Put(uint16_t{0})
      .Put(uint16_t{0})
      .Put(uint16_t{0})
      .Put(uint16_t{0})
      .Put(m.battery_remaining)
      .Done();
}
bool Unpack(const Frame& f, SysStatus* m) {
  if (!Fits<SysStatus>(f)) return false;
  uint32_t mask;
  uint16_t skip;
  Reader(f.payload, SysStatus::kLength)
      .Get(&mask)
      .Get(&mask)
      .Get(&mask)
      .Get(&skip)
      .Get(&m->voltage_battery_mv)
      .Get(&m->current_battery_ca)
      .Get(&skip)
      .Get(&skip)
      .Get(&skip)
      .Get(&skip)
      .Get(&skip)
      .Get(&skip)
      .Get(&m->battery_remaining);
  return true;
}

std::vector<uint8_t> Pack(const GlobalPositionInt& m) {
  return Writer(GlobalPositionInt::kLength)
      .Put(m.time_boot_ms)
      .Put(m.lat)
      .Put(m.lon)
      .Put(m.alt)
      .Put(m.relative_alt)
      .Put(m.vx)
      .Put(m.vy)
      .Put(m.vz)
      .Put(m.hdg)
      .Done();
}
bool Unpack(const Frame& f, GlobalPositionInt* m) {
  if (!Fits<GlobalPositionInt>(f)) return false;
  Reader(f.payload, GlobalPositionInt::kLength)
      .Get(&m->time_boot_ms)
      .Get(&m->lat)
      .Get(&m->lon)
      .Get(&m->alt)
      .Get(&m->relative_alt)
      .Get(&m->vx)
      .Get(&m->vy)
      .Get(&m->vz)
      .Get(&m->hdg);
  return true;
}

std::vector<uint8_t> Pack(const MissionRequest& m) {
  return Writer(MissionRequest::kLength)
      .Put(m.seq)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.mission_type)
      .Done();
}
bool Unpack(const Frame& f, MissionRequest* m) {
  if (!Fits<MissionRequest>(f)) return false;
  Reader(f.payload, MissionRequest::kLength)
      .Get(&m->seq)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->mission_type);
  return true;
}

std::vector<uint8_t> Pack(const MissionCurrent& m) {
  return Writer(MissionCurrent::kLength)
      .Put(m.seq)
      .Put(m.total)
      .Put(m.mission_state)
      .Put(m.mission_mode)
      .Put(m.mission_id)
      .Put(m.fence_id)
      .Put(m.rally_points_id)
      .Done();
}
bool Unpack(const Frame& f, MissionCurrent* m) {
  if (!Fits<MissionCurrent>(f)) return false;
  Reader(f.payload, MissionCurrent::kLength)
      .Get(&m->seq)
      .Get(&m->total)
      .Get(&m->mission_state)
      .Get(&m->mission_mode)
      .Get(&m->mission_id)
      .Get(&m->fence_id)
      .Get(&m->rally_points_id);
  return true;
}

std::vector<uint8_t> Pack(const MissionRequestList& m) {
  return Writer(MissionRequestList::kLength)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.mission_type)
      .Done();
}
bool Unpack(const Frame& f, MissionRequestList* m) {
  if (!Fits<MissionRequestList>(f)) return false;
  Reader(f.payload, MissionRequestList::kLength)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->mission_type);
  return true;
}

std::vector<uint8_t> Pack(const MissionCount& m) {
  return Writer(MissionCount::kLength)
      .Put(m.count)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.mission_type)
      .Put(m.opaque_id)
      .Done();
}
bool Unpack(const Frame& f, MissionCount* m) {
  if (!Fits<MissionCount>(f)) return false;
  Reader(f.payload, MissionCount::kLength)
      .Get(&m->count)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->mission_type)
      .Get(&m->opaque_id);
  return true;
}

std::vector<uint8_t> Pack(const MissionClearAll& m) {
  return Writer(MissionClearAll::kLength)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.mission_type)
      .Done();
}
bool Unpack(const Frame& f, MissionClearAll* m) {
  if (!Fits<MissionClearAll>(f)) return false;
  Reader(f.payload, MissionClearAll::kLength)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->mission_type);
  return true;
}

std::vector<uint8_t> Pack(const MissionItemReached& m) {
  return Writer(MissionItemReached::kLength).Put(m.seq).Done();
}
bool Unpack(const Frame& f, MissionItemReached* m) {
  if (!Fits<MissionItemReached>(f)) return false;
  Reader(f.payload, MissionItemReached::kLength).Get(&m->seq);
  return true;
}

std::vector<uint8_t> Pack(const MissionAck& m) {
  return Writer(MissionAck::kLength)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.type)
      .Put(m.mission_type)
      .Put(m.opaque_id)
      .Done();
}
bool Unpack(const Frame& f, MissionAck* m) {
  if (!Fits<MissionAck>(f)) return false;
  Reader(f.payload, MissionAck::kLength)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->type)
      .Get(&m->mission_type)
      .Get(&m->opaque_id);
  return true;
}

std::vector<uint8_t> Pack(const MissionRequestInt& m) {
  return Writer(MissionRequestInt::kLength)
      .Put(m.seq)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.mission_type)
      .Done();
}
bool Unpack(const Frame& f, MissionRequestInt* m) {
  if (!Fits<MissionRequestInt>(f)) return false;
  Reader(f.payload, MissionRequestInt::kLength)
      .Get(&m->seq)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->mission_type);
  return true;
}

std::vector<uint8_t> Pack(const MissionItemInt& m) {
  return Writer(MissionItemInt::kLength)
      .Put(m.param1)
      .Put(m.param2)
      .Put(m.param3)
      .Put(m.param4)
      .Put(m.x)
      .Put(m.y)
      .Put(m.z)
      .Put(m.seq)
      .Put(m.command)
      .Put(m.target_system)
      .Put(m.target_component)
      .Put(m.frame)
      .Put(m.current)
      .Put(m.autocontinue)
      .Put(m.mission_type)
      .Done();
}
bool Unpack(const Frame& f, MissionItemInt* m) {
  if (!Fits<MissionItemInt>(f)) return false;
  Reader(f.payload, MissionItemInt::kLength)
      .Get(&m->param1)
      .Get(&m->param2)
      .Get(&m->param3)
      .Get(&m->param4)
      .Get(&m->x)
      .Get(&m->y)
      .Get(&m->z)
      .Get(&m->seq)
      .Get(&m->command)
      .Get(&m->target_system)
      .Get(&m->target_component)
      .Get(&m->frame)
      .Get(&m->current)
      .Get(&m->autocontinue)
      .Get(&m->mission_type);
  return true;
}

std::vector<uint8_t> Pack(const CommandLong& m) {
  Writer w(CommandLong::kLength);
  for (float p : m.param) w.Put(p);
  return w.Put(m.command).Put(m.target_system).Put(m.target_component).Put(m.confirmation).Done();
}
bool Unpack(const Frame& f, CommandLong* m) {
  if (!Fits<CommandLong>(f)) return false;
  Reader r(f.payload, CommandLong::kLength);
  for (float& p : m->param) r.Get(&p);
  r.Get(&m->command).Get(&m->target_system).Get(&m->target_component).Get(&m->confirmation);
  return true;
}

std::vector<uint8_t> Pack(const CommandAck& m) {
  return Writer(CommandAck::kLength)
      .Put(m.command)
      .Put(m.result)
      .Put(m.progress)
      .Put(m.result_param2)
      .Put(m.target_system)
      .Put(m.target_component)
      .Done();
}
bool Unpack(const Frame& f, CommandAck* m) {
  if (!Fits<CommandAck>(f)) return false;
  Reader(f.payload, CommandAck::kLength)
      .Get(&m->command)
      .Get(&m->result)
      .Get(&m->progress)
      .Get(&m->result_param2)
      .Get(&m->target_system)
      .Get(&m->target_component);
  return true;
}

std::vector<uint8_t> Pack(const NamedValueFloat& m) {
  return Writer(NamedValueFloat::kLength).Put(m.time_boot_ms).Put(m.value).Chars(m.name, 10).Done();
}
bool Unpack(const Frame& f, NamedValueFloat* m) {
  if (!Fits<NamedValueFloat>(f)) return false;
  Reader(f.payload, NamedValueFloat::kLength)
      .Get(&m->time_boot_ms)
      .Get(&m->value)
      .Chars(&m->name, 10);
  return true;
}

namespace {
struct Known {
  uint32_t id;
  uint8_t crc_extra;
  const char* name;
};
constexpr Known kKnown[] = {
    {Heartbeat::kId, Heartbeat::kCrcExtra, "HEARTBEAT"},
    {SysStatus::kId, SysStatus::kCrcExtra, "SYS_STATUS"},
    {GlobalPositionInt::kId, GlobalPositionInt::kCrcExtra, "GLOBAL_POSITION_INT"},
    {MissionRequest::kId, MissionRequest::kCrcExtra, "MISSION_REQUEST"},
    {MissionCurrent::kId, MissionCurrent::kCrcExtra, "MISSION_CURRENT"},
    {MissionRequestList::kId, MissionRequestList::kCrcExtra, "MISSION_REQUEST_LIST"},
    {MissionCount::kId, MissionCount::kCrcExtra, "MISSION_COUNT"},
    {MissionClearAll::kId, MissionClearAll::kCrcExtra, "MISSION_CLEAR_ALL"},
    {MissionItemReached::kId, MissionItemReached::kCrcExtra, "MISSION_ITEM_REACHED"},
    {MissionAck::kId, MissionAck::kCrcExtra, "MISSION_ACK"},
    {MissionRequestInt::kId, MissionRequestInt::kCrcExtra, "MISSION_REQUEST_INT"},
    {MissionItemInt::kId, MissionItemInt::kCrcExtra, "MISSION_ITEM_INT"},
    {CommandLong::kId, CommandLong::kCrcExtra, "COMMAND_LONG"},
    {CommandAck::kId, CommandAck::kCrcExtra, "COMMAND_ACK"},
    {NamedValueFloat::kId, NamedValueFloat::kCrcExtra, "NAMED_VALUE_FLOAT"},
};
}  // namespace

int CrcExtraOf(uint32_t message_id) {
  for (const Known& k : kKnown)
    if (k.id == message_id) return k.crc_extra;
  return -1;
}

std::string MessageName(uint32_t message_id) {
  for (const Known& k : kKnown)
    if (k.id == message_id) return k.name;
  return "#" + std::to_string(message_id);
}

}  // namespace lakewatch::mavlink
