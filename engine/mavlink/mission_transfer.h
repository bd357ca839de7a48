// The MAVLink mission protocol from the ground station's side (docs/field-link.md): a list of
// items uploaded (MISSION_COUNT, the vehicle's MISSION_REQUEST_INT for each item, MISSION_ITEM_INT
// answers, its MISSION_ACK), then read back (MISSION_REQUEST_LIST, its MISSION_COUNT, a request
// per item, our MISSION_ACK) and compared item by item; only then is it verified. Every wait
// has a timeout and a bounded number of retries. Pure logic: frames in, frames out, time given.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mavlink/messages.h"

namespace lakewatch::mavlink {

enum class TransferState { kIdle, kUploading, kReadingBack, kVerified, kFailed };
const char* TransferStateName(TransferState s);

// How long each wait lasts. Until the vehicle's round trips are measured, timeout_s; then the
// retransmission timeout of RFC 6298 (smoothed round trip + 4 × its variation, from answers
// to requests sent once only), doubled at each retry, never under min_timeout_s nor over
// timeout_s: a fast link recovers a lost frame in tens of milliseconds, a slow radio is not
// flooded with repeats.
struct TransferTiming {
  double timeout_s = 0.4;       // the longest wait for an answer before sending again
  int retries = 8;              // then fail
  double min_timeout_s = 0.05;  // the shortest
};

class MissionTransfer {
 public:
  using Send = std::function<void(const std::vector<uint8_t>& frame)>;

  MissionTransfer(uint8_t mission_type, TransferTiming timing)
      : mission_type_(mission_type), timing_(timing) {}

  // Starts uploading `items` (their seq are set here, 0..n-1) to the vehicle; a transfer in
  // progress is abandoned (the vehicle's own timeout ends its side).
  void Start(std::vector<MissionItemInt> items, uint8_t target_system, uint8_t target_component,
             double now, Sender& sender, const Send& send);
  // A frame from the vehicle.
  void OnFrame(const Frame& frame, double now, Sender& sender, const Send& send);
  // Timeouts and retries.
  void OnTick(double now, Sender& sender, const Send& send);

  TransferState state() const { return state_; }
  const std::string& failure() const { return failure_; }  // why kFailed, in words
  const std::vector<MissionItemInt>& items() const { return items_; }
  int resends() const { return resends_; }
  double started_at() const { return started_at_; }
  double finished_at() const { return finished_at_; }
  // The wait before the next retry (see TransferTiming), and the smoothed round trip so far
  // (-1 before the first).
  double timeout() const;
  double smoothed_round_trip() const { return srtt_; }

 private:
  void Fail(const std::string& why, double now);
  // The upload from its count (a first one, or sent again after a read-back said so).
  void BeginUpload(double now, Sender& sender, const Send& send);
  void StartReadBack(double now, Sender& sender, const Send& send);
  void SendRequestList(Sender& sender, const Send& send);
  void SendCount(Sender& sender, const Send& send);
  void SendItem(uint16_t seq, Sender& sender, const Send& send);
  void RequestReadBack(uint16_t seq, Sender& sender, const Send& send);
  // Read-back item `seq` against what was sent; "" when it matches.
  std::string Compare(const MissionItemInt& got) const;
  // The answer to what was last sent has come: a round-trip sample unless it was resent.
  void Answered(double now);

  uint8_t mission_type_;
  TransferTiming timing_;
  TransferState state_ = TransferState::kIdle;
  std::vector<MissionItemInt> items_;
  uint8_t target_system_ = 0, target_component_ = 0;
  // Uploading: the highest seq the vehicle asked for (-1: none yet). Reading back: the item
  // awaited (-1: the count).
  int progress_ = -1;
  bool hinted_ = false;  // progress_ was taken from a MAV_MISSION_INVALID_SEQUENCE answer
  double last_heard_ = 0;
  int tries_ = 0;   // waits since the vehicle was last heard: the retries spent
  int resent_ = 0;  // resends since the transfer last moved on: the wait's doubling
  int invalid_answers_ = 0;
  int denials_ = 0;  // MAV_MISSION_DENIED answers to this upload
  static constexpr int kMaxInvalidAnswers = 100;
  int resends_ = 0;
  int count_mismatches_ = 0;  // read-back counts that were not the upload's
  int restarts_ = 0;          // uploads begun again after such a read-back
  double started_at_ = 0, finished_at_ = 0;
  std::string failure_;
  double srtt_ = -1, rttvar_ = 0;  // RFC 6298's estimators, kept from one transfer to the next
};

// The protocol's name for a MISSION_ACK result ("MAV_MISSION_NO_SPACE").
std::string MissionResultName(uint8_t result);

}  // namespace lakewatch::mavlink
