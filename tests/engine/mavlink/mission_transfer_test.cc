#include "mavlink/mission_transfer.h"

#include <gtest/gtest.h>

#include <deque>
#include <random>

namespace lakewatch::mavlink {
namespace {

// A vehicle's side of the mission protocol, as this test's own small responder (the link's
// independent peer is the fake Rover, scripts/fake-rover): it asks for items one by one,
// acks, answers read-back, keeps item 0 as its home, and overwrites its last slot when an
// upload is larger than its capacity (as ArduPilot does); it sets no timers of its own, so
// every lost frame is recovered by the ground side's retries.
class TestVehicle {
 public:
  explicit TestVehicle(size_t capacity) : capacity_(capacity) {}
  void OnFrame(const Frame& f, Sender& s, std::vector<std::vector<uint8_t>>* out) {
    MissionCount count;
    MissionItemInt item;
    MissionRequestList list;
    MissionRequestInt request;
    if (Unpack(f, &count)) {
      expected_ = count.count;
      incoming_.clear();
      MissionRequestInt r;
      r.seq = 0;
      r.mission_type = count.mission_type;
      out->push_back(s.Encode(r));
    } else if (Unpack(f, &item)) {
      if (item.seq > incoming_.size()) return;
      // An item it has already: our request for the next was lost, so ask for it again.
      if (item.seq == incoming_.size()) incoming_.push_back(item);
      if (incoming_.size() < expected_) {
        MissionRequestInt r;
        r.seq = static_cast<uint16_t>(incoming_.size());
        r.mission_type = item.mission_type;
        out->push_back(s.Encode(r));
      } else {
        stored_ = incoming_;
        if (stored_.size() > capacity_) {
          stored_[capacity_ - 1] = stored_.back();
          stored_.resize(capacity_);
        }
        stored_[0].x = 1;  // its own home
        MissionAck ack;
        ack.mission_type = item.mission_type;
        out->push_back(s.Encode(ack));
      }
    } else if (Unpack(f, &list)) {
      MissionCount c;
      c.count = static_cast<uint16_t>(stored_.size());
      c.mission_type = list.mission_type;
      out->push_back(s.Encode(c));
    } else if (Unpack(f, &request) && request.seq < stored_.size()) {
      out->push_back(s.Encode(stored_[request.seq]));
    }
  }

 private:
  size_t capacity_;
  size_t expected_ = 0;
  std::vector<MissionItemInt> incoming_, stored_;
};

std::vector<MissionItemInt> Route(int n) {
  std::vector<MissionItemInt> items(n);
  for (int i = 0; i < n; ++i) {
    items[i].command = kCmdNavWaypoint;
    items[i].frame = kFrameGlobalRelativeAltInt;
    items[i].x = -253000000 + 1000 * i;
    items[i].y = -573000000 - 1000 * i;
  }
  return items;
}

// Runs a transfer against the vehicle over a link that loses `loss` of the frames each way.
MissionTransfer RunTransfer(TestVehicle& vehicle, int items, double loss, uint32_t seed,
                            double* took) {
  MissionTransfer transfer(kMissionTypeMission, TransferTiming{0.2, 8});
  Sender ground(255, 190), boat(1, 1);
  std::mt19937 rng(seed);
  std::bernoulli_distribution lost(loss);
  std::deque<std::vector<uint8_t>> to_boat, to_ground;
  auto send = [&](const std::vector<uint8_t>& f) {
    if (!lost(rng)) to_boat.push_back(f);
  };
  double now = 0;
  transfer.Start(Route(items), 1, 1, now, ground, send);
  FrameParser at_boat, at_ground;
  while (now < 60 && (transfer.state() == TransferState::kUploading ||
                      transfer.state() == TransferState::kReadingBack)) {
    now += 0.01;
    while (!to_boat.empty()) {
      std::vector<Frame> frames;
      at_boat.Feed(to_boat.front().data(), to_boat.front().size(), &frames);
      to_boat.pop_front();
      std::vector<std::vector<uint8_t>> answers;
      for (const Frame& f : frames) vehicle.OnFrame(f, boat, &answers);
      for (auto& a : answers)
        if (!lost(rng)) to_ground.push_back(a);
    }
    while (!to_ground.empty()) {
      std::vector<Frame> frames;
      at_ground.Feed(to_ground.front().data(), to_ground.front().size(), &frames);
      to_ground.pop_front();
      for (const Frame& f : frames) transfer.OnFrame(f, now, ground, send);
    }
    transfer.OnTick(now, ground, send);
  }
  *took = now;
  return transfer;
}

TEST(MissionTransfer, UploadsAndVerifiesByReadBack) {
  TestVehicle vehicle(100);
  double took = 0;
  const MissionTransfer t = RunTransfer(vehicle, 9, 0.0, 1, &took);
  EXPECT_EQ(t.state(), TransferState::kVerified) << t.failure();
  EXPECT_EQ(t.resends(), 0);
  EXPECT_LT(took, 0.5);
}

TEST(MissionTransfer, RidesThroughLossByRetries) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    TestVehicle vehicle(100);
    double took = 0;
    const MissionTransfer t = RunTransfer(vehicle, 9, 0.2, seed, &took);
    EXPECT_EQ(t.state(), TransferState::kVerified) << "seed " << seed << ": " << t.failure();
  }
}

TEST(MissionTransfer, AnOverCapacityUploadIsCaughtByTheReadBack) {
  TestVehicle vehicle(5);  // takes the upload and overwrites its last slot
  double took = 0;
  const MissionTransfer t = RunTransfer(vehicle, 9, 0.0, 1, &took);
  EXPECT_EQ(t.state(), TransferState::kFailed);
  EXPECT_EQ(t.failure(), "read-back: the vehicle holds 5 items, 9 were sent");
}

TEST(MissionTransfer, ASilentVehicleFailsAfterItsRetriesInWords) {
  MissionTransfer transfer(kMissionTypeFence, TransferTiming{0.2, 3});
  Sender ground(255, 190);
  int sent = 0;
  auto send = [&](const std::vector<uint8_t>&) { ++sent; };
  transfer.Start(Route(4), 1, 1, 0.0, ground, send);
  for (double now = 0; now < 2; now += 0.05) transfer.OnTick(now, ground, send);
  EXPECT_EQ(transfer.state(), TransferState::kFailed);
  EXPECT_EQ(transfer.failure(), "no answer to MISSION_COUNT after 3 retries");
  EXPECT_EQ(sent, 4);  // the count and three retries
}

TEST(MissionTransfer, ARefusalIsReportedWithTheProtocolsName) {
  MissionTransfer transfer(kMissionTypeMission, TransferTiming{});
  Sender ground(255, 190), boat(1, 1);
  auto send = [](const std::vector<uint8_t>&) {};
  transfer.Start(Route(4), 1, 1, 0.0, ground, send);
  MissionAck ack;
  ack.type = kMissionNoSpace;
  const std::vector<uint8_t> bytes = boat.Encode(ack);
  FrameParser p;
  std::vector<Frame> frames;
  p.Feed(bytes.data(), bytes.size(), &frames);
  transfer.OnFrame(frames.at(0), 0.1, ground, send);
  EXPECT_EQ(transfer.state(), TransferState::kFailed);
  EXPECT_EQ(transfer.failure(),
            "the vehicle refused the upload: MAV_MISSION_NO_SPACE (4 items: more than it holds)");
}

}  // namespace
}  // namespace lakewatch::mavlink
