#include "mavlink/mission_transfer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <random>

namespace lakewatch::mavlink {
namespace {

// A vehicle's side of the mission protocol, as this test's own small responder (the link's
// independent peer is the fake Rover, scripts/fake-rover): it asks for items one by one,
// acks, answers read-back, keeps item 0 as its home, and overwrites its last slot when an
// upload is larger than its capacity (as ArduPilot does); it sets no timers of its own, so
// every lost frame is recovered by the ground side's retries.
//
// Like ArduPilot (its MissionItemProtocol), `ardupilot` makes it answer an item it did not ask
// for with MAV_MISSION_INVALID_SEQUENCE, refuse read-back during an upload with
// MAV_MISSION_DENIED, and ask again for the item it waits for after 1 s of silence.
class TestVehicle {
 public:
  explicit TestVehicle(size_t capacity, bool ardupilot = false)
      : capacity_(capacity), ardupilot_(ardupilot) {}
  void OnTick(double now, Sender& s, std::vector<std::vector<uint8_t>>* out) {
    if (!ardupilot_ || !receiving_ || now - last_request_ < 1.0) return;
    last_request_ = now;
    Request(static_cast<uint16_t>(incoming_.size()), s, out);
  }
  void OnFrame(const Frame& f, double now, Sender& s, std::vector<std::vector<uint8_t>>* out) {
    MissionCount count;
    MissionItemInt item;
    MissionRequestList list;
    MissionRequestInt request;
    if (Unpack(f, &count)) {
      expected_ = count.count;
      incoming_.clear();
      receiving_ = true;
      last_request_ = now;
      Request(0, s, out);
    } else if (Unpack(f, &item)) {
      if (ardupilot_ && (!receiving_ || item.seq != incoming_.size())) {
        if (receiving_) Ack(kMissionInvalidSequence, s, out);
        return;
      }
      if (item.seq > incoming_.size()) return;
      // An item it has already: our request for the next was lost, so ask for it again.
      if (item.seq == incoming_.size()) incoming_.push_back(item);
      last_request_ = now;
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
        receiving_ = false;
        Ack(kMissionAccepted, s, out);
      }
    } else if (ardupilot_ && receiving_ && (Unpack(f, &list) || Unpack(f, &request))) {
      Ack(kMissionDenied, s, out);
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
  void Request(uint16_t seq, Sender& s, std::vector<std::vector<uint8_t>>* out) {
    MissionRequestInt r;
    r.seq = seq;
    r.mission_type = kMissionTypeMission;
    out->push_back(s.Encode(r));
  }
  void Ack(uint8_t result, Sender& s, std::vector<std::vector<uint8_t>>* out) {
    MissionAck ack;
    ack.type = result;
    ack.mission_type = kMissionTypeMission;
    out->push_back(s.Encode(ack));
  }

  size_t capacity_;
  bool ardupilot_;
  bool receiving_ = false;
  double last_request_ = 0;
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
// With `late_count`, a copy of the first MISSION_COUNT reaches the vehicle just as the
// read-back begins (a duplicated packet, delayed).
MissionTransfer RunTransfer(TestVehicle& vehicle, int items, double loss, uint32_t seed,
                            double* took, TransferTiming timing = TransferTiming{0.2, 8, 0.05},
                            bool late_count = false) {
  MissionTransfer transfer(kMissionTypeMission, timing);
  Sender ground(255, 190), boat(1, 1);
  std::mt19937 rng(seed);
  std::bernoulli_distribution lost(loss);
  std::deque<std::vector<uint8_t>> to_boat, to_ground;
  std::deque<std::pair<double, std::vector<uint8_t>>> late;
  double now = 0;
  auto send = [&](const std::vector<uint8_t>& f) {
    if (late_count && late.empty() && f.size() > 9 && f[7] == MissionCount::kId)
      late.push_back({-1, f});
    if (!lost(rng)) to_boat.push_back(f);
  };
  transfer.Start(Route(items), 1, 1, now, ground, send);
  FrameParser at_boat, at_ground;
  while (now < 60 && (transfer.state() == TransferState::kUploading ||
                      transfer.state() == TransferState::kReadingBack)) {
    now += 0.01;
    if (!late.empty() && late.front().first < 0 &&
        transfer.state() == TransferState::kReadingBack) {
      to_boat.push_back(late.front().second);
      late.front().first = now;  // delivered
    }
    while (!to_boat.empty()) {
      std::vector<Frame> frames;
      at_boat.Feed(to_boat.front().data(), to_boat.front().size(), &frames);
      to_boat.pop_front();
      std::vector<std::vector<uint8_t>> answers;
      for (const Frame& f : frames) vehicle.OnFrame(f, now, boat, &answers);
      for (auto& a : answers)
        if (!lost(rng)) to_ground.push_back(a);
    }
    std::vector<std::vector<uint8_t>> asked;
    vehicle.OnTick(now, boat, &asked);
    for (auto& a : asked)
      if (!lost(rng)) to_ground.push_back(a);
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

// ArduPilot answers a repeated item with MAV_MISSION_INVALID_SEQUENCE: no failure, the next
// item goes at once.
TEST(MissionTransfer, ArduPilotsInvalidSequenceAnswerIsNoFailure) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    TestVehicle vehicle(100, true);
    double took = 0;
    const MissionTransfer t = RunTransfer(vehicle, 9, 0.2, seed, &took);
    EXPECT_EQ(t.state(), TransferState::kVerified) << "seed " << seed << ": " << t.failure();
  }
}

// Once round trips are measured, a retry waits their RFC 6298 timeout (here the floor: the
// simulated link answers within its 10 ms tick), not the longest wait: over lossy links the
// same transfers take far less time than with a fixed wait.
TEST(MissionTransfer, RetriesWaitTheMeasuredRoundTripNotTheLongestWait) {
  std::vector<double> adaptive, fixed;
  for (uint32_t seed = 1; seed <= 21; ++seed) {
    TestVehicle a(100, true), b(100, true);
    double took = 0;
    const MissionTransfer t = RunTransfer(a, 9, 0.1, seed, &took, TransferTiming{0.4, 8, 0.05});
    ASSERT_EQ(t.state(), TransferState::kVerified) << t.failure();
    EXPECT_GE(t.smoothed_round_trip(), 0.0);
    EXPECT_LE(t.smoothed_round_trip(), 0.02);
    EXPECT_DOUBLE_EQ(t.timeout(), 0.05);  // the floor, no retry under way
    adaptive.push_back(took);
    ASSERT_EQ(RunTransfer(b, 9, 0.1, seed, &took, TransferTiming{0.4, 8, 0.4}).state(),
              TransferState::kVerified);
    fixed.push_back(took);
  }
  std::sort(adaptive.begin(), adaptive.end());
  std::sort(fixed.begin(), fixed.end());
  EXPECT_LT(adaptive[10], 0.5 * fixed[10]) << adaptive[10] << " s vs " << fixed[10] << " s";
}

// Each retry doubles the wait, up to the longest.
TEST(MissionTransfer, EachRetryDoublesTheWaitUpToTheLongest) {
  TestVehicle vehicle(100);
  double took = 0;
  MissionTransfer t = RunTransfer(vehicle, 3, 0.0, 1, &took, TransferTiming{0.4, 8, 0.05});
  ASSERT_EQ(t.state(), TransferState::kVerified);
  Sender ground(255, 190);
  std::vector<double> resent_at;
  auto send = [&](const std::vector<uint8_t>&) {};
  double now = 10;
  t.Start(Route(3), 1, 1, now, ground, [&](const std::vector<uint8_t>&) {});
  int resends = t.resends();
  for (; now < 12 && t.state() == TransferState::kUploading; now += 0.001) {
    t.OnTick(now, ground, send);
    if (t.resends() != resends) resent_at.push_back(now);
    resends = t.resends();
  }
  ASSERT_GE(resent_at.size(), 5u);
  const double first = resent_at[0] - 10;
  EXPECT_NEAR(first, 0.05, 0.002);
  EXPECT_NEAR(resent_at[1] - resent_at[0], 0.1, 0.002);
  EXPECT_NEAR(resent_at[2] - resent_at[1], 0.2, 0.002);
  EXPECT_NEAR(resent_at[3] - resent_at[2], 0.4, 0.002);  // the longest wait
  EXPECT_NEAR(resent_at[4] - resent_at[3], 0.4, 0.002);
}

// A late copy of the count restarts the vehicle's upload after it acked: it refuses the
// read-back (MAV_MISSION_DENIED) until it has the items again, which are sent again.
TEST(MissionTransfer, AReadBackRefusedByAnUploadUnderWaySendsTheUploadAgain) {
  TestVehicle vehicle(100, true);
  double took = 0;
  const MissionTransfer t =
      RunTransfer(vehicle, 9, 0.0, 1, &took, TransferTiming{0.2, 8, 0.05}, true);
  EXPECT_EQ(t.state(), TransferState::kVerified) << t.failure();
  EXPECT_GT(t.resends(), 0);  // the upload went again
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

// A MISSION_ACK with `result` as the ground station receives it from `boat`.
Frame AckFrom(Sender& boat, uint8_t result) {
  MissionAck ack;
  ack.type = result;
  const std::vector<uint8_t> bytes = boat.Encode(ack);
  FrameParser p;
  std::vector<Frame> frames;
  p.Feed(bytes.data(), bytes.size(), &frames);
  return frames.at(0);
}

TEST(MissionTransfer, ARefusalIsReportedWithTheProtocolsName) {
  MissionTransfer transfer(kMissionTypeMission, TransferTiming{});
  Sender ground(255, 190), boat(1, 1);
  auto send = [](const std::vector<uint8_t>&) {};
  transfer.Start(Route(4), 1, 1, 0.0, ground, send);
  const Frame ack = AckFrom(boat, kMissionNoSpace);
  transfer.OnFrame(ack, 0.1, ground, send);
  EXPECT_EQ(transfer.state(), TransferState::kFailed);
  EXPECT_EQ(transfer.failure(),
            "the vehicle refused the upload: MAV_MISSION_NO_SPACE (4 items: more than it holds)");
}

// One MAV_MISSION_DENIED may be a late answer to an earlier read-back; the vehicle's own
// refusal comes again at each resent count.
TEST(MissionTransfer, ADenialRepeatedIsARefusalOneAloneIsNot) {
  MissionTransfer transfer(kMissionTypeMission, TransferTiming{});
  Sender ground(255, 190), boat(1, 1);
  auto send = [](const std::vector<uint8_t>&) {};
  transfer.Start(Route(4), 1, 1, 0.0, ground, send);
  const Frame ack = AckFrom(boat, kMissionDenied);
  transfer.OnFrame(ack, 0.1, ground, send);
  EXPECT_EQ(transfer.state(), TransferState::kUploading);
  transfer.OnFrame(ack, 0.5, ground, send);
  EXPECT_EQ(transfer.state(), TransferState::kUploading);
  transfer.OnFrame(ack, 0.9, ground, send);
  EXPECT_EQ(transfer.state(), TransferState::kFailed);
  EXPECT_EQ(transfer.failure(), "the vehicle refused the upload: MAV_MISSION_DENIED");
}

}  // namespace
}  // namespace lakewatch::mavlink
