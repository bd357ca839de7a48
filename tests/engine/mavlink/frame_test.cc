#include "mavlink/frame.h"

#include <gtest/gtest.h>

#include <string>

#include "mavlink/messages.h"

namespace lakewatch::mavlink {
namespace {

TEST(MavlinkFrame, CrcIsMcrf4xxWithItsCheckValue) {
  // CRC-16/MCRF4XX's catalogued check value: "123456789" -> 0x6F91.
  const std::string check = "123456789";
  EXPECT_EQ(Crc16(reinterpret_cast<const uint8_t*>(check.data()), check.size()), 0x6F91);
}

TEST(MavlinkFrame, HeartbeatBytesAreTheProtocolsLayout) {
  Heartbeat hb;
  hb.custom_mode = 10;  // AUTO
  hb.type = kMavTypeSurfaceBoat;
  hb.autopilot = kAutopilotArduPilot;
  hb.base_mode = kModeFlagCustomModeEnabled | kModeFlagSafetyArmed;
  hb.system_status = 4;
  Sender sender(1, 1);
  const std::vector<uint8_t> bytes = sender.Encode(hb);
  ASSERT_EQ(bytes.size(), 10u + 9u + 2u);
  const std::vector<uint8_t> head = {0xFD, 9, 0, 0, 0, 1, 1, 0, 0, 0};
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 10), head);
  const std::vector<uint8_t> payload = {10, 0, 0, 0, 11, 3, 129, 4, 3};
  EXPECT_EQ(std::vector<uint8_t>(bytes.begin() + 10, bytes.begin() + 19), payload);
  uint16_t crc = Crc16(bytes.data() + 1, 18);
  const uint8_t extra = 50;
  crc = Crc16(&extra, 1, crc);
  EXPECT_EQ(bytes[19], crc & 0xFF);
  EXPECT_EQ(bytes[20], crc >> 8);
}

TEST(MavlinkFrame, TrailingZerosAreCutAndReadBackAsZeros) {
  MissionAck ack;
  ack.target_system = 7;
  ack.target_component = 1;
  ack.type = kMissionAccepted;  // 0, as are mission_type and opaque_id: cut on the wire
  Sender sender(255, 190);
  const std::vector<uint8_t> bytes = sender.Encode(ack);
  EXPECT_EQ(bytes[1], 2);  // target system and component only
  std::vector<Frame> frames;
  FrameParser parser;
  parser.Feed(bytes.data(), bytes.size(), &frames);
  ASSERT_EQ(frames.size(), 1u);
  MissionAck back;
  back.type = 99;
  back.opaque_id = 5;
  ASSERT_TRUE(Unpack(frames[0], &back));
  EXPECT_EQ(back.target_system, 7);
  EXPECT_EQ(back.type, 0);
  EXPECT_EQ(back.opaque_id, 0u);
  // An all-zero payload keeps one byte.
  MissionItemReached zero;
  EXPECT_EQ(sender.Encode(zero)[1], 1);
}

// node-mavlink (and so the fake boats) sends an all-zero message with no payload bytes at
// all: it reads as every field zero (under make sanitize this was a memcpy from null).
TEST(MavlinkFrame, AFrameWithNoPayloadBytesReadsAsAllZeros) {
  Frame empty;
  empty.message_id = Heartbeat::kId;
  ASSERT_TRUE(empty.payload.empty());
  Heartbeat hb;
  hb.custom_mode = 10;
  hb.type = 11;
  ASSERT_TRUE(Unpack(empty, &hb));
  EXPECT_EQ(hb.custom_mode, 0u);
  EXPECT_EQ(hb.type, 0);
  EXPECT_EQ(hb.mavlink_version, 0);
}

TEST(MavlinkFrame, ParserFindsFramesSplitJoinedAndAfterGarbageAndCorruption) {
  Sender sender(3, 1);
  GlobalPositionInt p;
  p.lat = -253395000;
  p.lon = -573262000;
  p.hdg = 9000;
  NamedValueFloat v;
  v.name = "CONC";
  v.value = 0.25f;
  const std::vector<uint8_t> a = sender.Encode(p), b = sender.Encode(v);
  std::vector<uint8_t> stream = {0x00, 0xFD, 0x13};  // garbage, and a false magic
  std::vector<uint8_t> bad = a;
  bad[12] ^= 0x40;  // a corrupted copy: dropped
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), b.begin(), b.end());
  FrameParser parser;
  std::vector<Frame> frames;
  parser.Feed(stream.data(), 17, &frames);  // in two pieces
  parser.Feed(stream.data() + 17, stream.size() - 17, &frames);
  ASSERT_EQ(frames.size(), 2u);
  GlobalPositionInt p2;
  ASSERT_TRUE(Unpack(frames[0], &p2));
  EXPECT_EQ(p2.lat, p.lat);
  EXPECT_EQ(p2.lon, p.lon);
  EXPECT_EQ(p2.hdg, 9000);
  EXPECT_EQ(frames[0].sequence, 0);
  EXPECT_EQ(frames[1].sequence, 1);
  NamedValueFloat v2;
  ASSERT_TRUE(Unpack(frames[1], &v2));
  EXPECT_EQ(v2.name, "CONC");
  EXPECT_FLOAT_EQ(v2.value, 0.25f);
  EXPECT_GE(parser.counts().bad_checksum, 1u);  // the corrupted frame (and the false magic)
  EXPECT_FALSE(Unpack(frames[1], &p2));         // another message
}

TEST(MavlinkFrame, EveryMessageRoundTrips) {
  Sender sender(1, 1);
  FrameParser parser;
  auto round = [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    const std::vector<uint8_t> bytes = sender.Encode(m);
    std::vector<Frame> frames;
    parser.Feed(bytes.data(), bytes.size(), &frames);
    EXPECT_EQ(frames.size(), 1u) << MessageName(M::kId);
    M back;
    EXPECT_TRUE(!frames.empty() && Unpack(frames[0], &back)) << MessageName(M::kId);
    return back;
  };
  MissionItemInt item;
  item.param1 = 1.5f;
  item.param4 = -2.0f;
  item.x = -253395123;
  item.y = -573262456;
  item.z = 0.5f;
  item.seq = 7;
  item.command = kCmdNavWaypoint;
  item.frame = kFrameGlobalRelativeAltInt;
  item.mission_type = kMissionTypeFence;
  const MissionItemInt item2 = round(item);
  EXPECT_EQ(item2.x, item.x);
  EXPECT_EQ(item2.y, item.y);
  EXPECT_EQ(item2.seq, 7);
  EXPECT_EQ(item2.command, kCmdNavWaypoint);
  EXPECT_EQ(item2.frame, kFrameGlobalRelativeAltInt);
  EXPECT_EQ(item2.mission_type, kMissionTypeFence);
  EXPECT_FLOAT_EQ(item2.param4, -2.0f);
  CommandLong command;
  command.param[0] = 1;
  command.param[1] = kRoverHold;
  command.param[6] = 7;
  command.command = kCmdDoSetMode;
  const CommandLong command2 = round(command);
  EXPECT_EQ(command2.command, kCmdDoSetMode);
  EXPECT_FLOAT_EQ(command2.param[1], 4.0f);
  EXPECT_FLOAT_EQ(command2.param[6], 7.0f);
  SysStatus status;
  status.voltage_battery_mv = 12600;
  status.battery_remaining = 87;
  EXPECT_EQ(round(status).battery_remaining, 87);
  EXPECT_EQ(round(status).voltage_battery_mv, 12600);
  MissionCurrent current;
  current.seq = 3;
  current.total = 9;
  EXPECT_EQ(round(current).total, 9);
  MissionCount count;
  count.count = 300;
  EXPECT_EQ(round(count).count, 300);
  CommandAck ack;
  ack.command = kCmdDoSetMode;
  ack.result = 4;
  EXPECT_EQ(round(ack).result, 4);
  NamedValueFloat full;
  full.name = "ABCDEFGHIJ";  // all ten characters, no terminator
  EXPECT_EQ(round(full).name, "ABCDEFGHIJ");
  EXPECT_EQ(round(MissionRequestInt{}).seq, 0);
  EXPECT_EQ(round(MissionRequest{}).seq, 0);
  EXPECT_EQ(round(MissionRequestList{}).mission_type, 0);
  EXPECT_EQ(round(MissionClearAll{}).mission_type, 0);
  EXPECT_EQ(round(MissionItemReached{}).seq, 0);
  EXPECT_EQ(round(MissionAck{}).type, 0);
  EXPECT_EQ(round(Heartbeat{}).mavlink_version, 3);
  EXPECT_EQ(round(GlobalPositionInt{}).lat, 0);
}

}  // namespace
}  // namespace lakewatch::mavlink
