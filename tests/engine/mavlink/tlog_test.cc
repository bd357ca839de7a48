#include "mavlink/tlog.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "mavlink/messages.h"

namespace lakewatch::mavlink {
namespace {

TEST(Tlog, RecordsAreABigEndianTimeThenThePacket) {
  const std::string path = testing::TempDir() + "/link-" + std::to_string(getpid()) + ".tlog";
  std::remove(path.c_str());
  Sender s(1, 1);
  const std::vector<uint8_t> a = s.Encode(Heartbeat{}), b = s.Encode(MissionItemReached{});
  {
    TlogWriter w;
    ASSERT_TRUE(w.Open(path)) << w.error();
    w.Append(0x0102030405060708ULL, a.data(), a.size());
    w.Append(1735000000000000ULL, b.data(), b.size());
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  const std::string file = bytes.str();
  ASSERT_EQ(file.size(), 8 + a.size() + 8 + b.size());
  EXPECT_EQ(static_cast<uint8_t>(file[0]), 0x01);
  EXPECT_EQ(static_cast<uint8_t>(file[7]), 0x08);
  EXPECT_EQ(static_cast<uint8_t>(file[8]), kMagicV2);
  std::string error;
  std::vector<TlogRecord> records = ReadTlog(file, &error);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(error, "");
  EXPECT_EQ(records[1].time_us, 1735000000000000ULL);
  EXPECT_EQ(records[1].packet, b);
  // A torn last record is left out; bytes of another kind are named.
  records = ReadTlog(file.substr(0, file.size() - 3), &error);
  EXPECT_EQ(records.size(), 1u);
  EXPECT_EQ(error, "");
  records = ReadTlog(std::string(12, 'x'), &error);
  EXPECT_TRUE(records.empty());
  EXPECT_EQ(error, "not a MAVLink telemetry log: byte 8 should start a packet (0xFD or 0xFE)");
  std::remove(path.c_str());
}

}  // namespace
}  // namespace lakewatch::mavlink
