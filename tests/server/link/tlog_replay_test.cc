#include "link/tlog_replay.h"

#include <gtest/gtest.h>

#include "mavlink/messages.h"

namespace lakewatch {
namespace {

using namespace mavlink;

// A .tlog record: the time as a big-endian uint64 of microseconds, then the packet.
void Record(std::string* log, uint64_t time_us, const std::vector<uint8_t>& packet) {
  for (int i = 7; i >= 0; --i) log->push_back(static_cast<char>((time_us >> (8 * i)) & 0xFF));
  log->append(packet.begin(), packet.end());
}

NamedValueFloat Reading(const std::string& name, uint32_t time_boot_ms, float value) {
  NamedValueFloat m;
  m.name = name;
  m.time_boot_ms = time_boot_ms;
  m.value = value;
  return m;
}

GlobalPositionInt Position(double lon, double lat) {
  GlobalPositionInt p;
  p.lon = static_cast<int32_t>(lon * 1e7);
  p.lat = static_cast<int32_t>(lat * 1e7);
  return p;
}

// A boat's log, both directions: the ground station's packets, a reading before any position
// (it has no place), readings of another sensor, and readings after each position.
TEST(TlogReplay, ReadingsOfTheSensorAtTheLastPositionReported) {
  Sender boat(1, 1), gcs(255, 190);
  Heartbeat boat_heartbeat;
  boat_heartbeat.type = 10;
  Heartbeat gcs_heartbeat;
  gcs_heartbeat.type = 6;
  std::string log;
  Record(&log, 1000, gcs.Encode(gcs_heartbeat));
  Record(&log, 2000, boat.Encode(boat_heartbeat));
  Record(&log, 3000, boat.Encode(Reading("CONC", 100, 0.9f)));  // no position yet
  Record(&log, 4000, boat.Encode(Position(-57.1, -25.3)));
  Record(&log, 5000, boat.Encode(Reading("CONC", 1500, 0.25f)));
  Record(&log, 6000, boat.Encode(Reading("TEMP", 1600, 21.5f)));
  MissionCount count;
  count.count = 3;
  Record(&log, 6500, gcs.Encode(count));
  Record(&log, 7000, boat.Encode(Position(-57.2, -25.4)));
  Record(&log, 8000, boat.Encode(Reading("CONC", 2750, 0.5f)));
  const Result<TlogReplay> replay = ReplayTlog(log, "CONC");
  ASSERT_TRUE(replay.ok()) << replay.message();
  EXPECT_EQ(replay.value().records, 9);
  EXPECT_EQ(replay.value().torn, "");
  const std::vector<LinkReading>& r = replay.value().readings;
  ASSERT_EQ(r.size(), 2u);
  EXPECT_DOUBLE_EQ(r[0].time, 1.5);
  EXPECT_DOUBLE_EQ(r[0].value, 0.25);
  EXPECT_NEAR(r[0].position.lon, -57.1, 1e-7);
  EXPECT_NEAR(r[0].position.lat, -25.3, 1e-7);
  EXPECT_DOUBLE_EQ(r[1].time, 2.75);
  EXPECT_NEAR(r[1].position.lon, -57.2, 1e-7);
  EXPECT_NEAR(r[1].position.lat, -25.4, 1e-7);
  // Another sensor's name reads the other readings.
  const Result<TlogReplay> temp = ReplayTlog(log, "TEMP");
  ASSERT_TRUE(temp.ok());
  ASSERT_EQ(temp.value().readings.size(), 1u);
  EXPECT_FLOAT_EQ(static_cast<float>(temp.value().readings[0].value), 21.5f);
  // A torn last record is left out, and said.
  const Result<TlogReplay> torn = ReplayTlog(log.substr(0, log.size() - 3), "CONC");
  ASSERT_TRUE(torn.ok());
  EXPECT_EQ(torn.value().readings.size(), 1u);
}

TEST(TlogReplay, BytesThatAreNoTlogAreRefusedInWords) {
  const Result<TlogReplay> csv = ReplayTlog("vehicle,time,value\nalpha,1,0.3\n", "CONC");
  ASSERT_FALSE(csv.ok());
  EXPECT_NE(csv.message().find("tlog: no MAVLink record"), std::string::npos) << csv.message();
  EXPECT_NE(csv.message().find("0xFD"), std::string::npos) << csv.message();
  EXPECT_FALSE(ReplayTlog("", "CONC").ok());
}

}  // namespace
}  // namespace lakewatch
