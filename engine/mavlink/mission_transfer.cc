#include "mavlink/mission_transfer.h"

#include <algorithm>
#include <cmath>

namespace lakewatch::mavlink {

const char* TransferStateName(TransferState s) {
  switch (s) {
    case TransferState::kIdle:
      return "idle";
    case TransferState::kUploading:
      return "uploading";
    case TransferState::kReadingBack:
      return "reading back";
    case TransferState::kVerified:
      return "verified";
    case TransferState::kFailed:
      return "failed";
  }
  return "?";
}

std::string MissionResultName(uint8_t result) {
  static const char* const kNames[] = {
      "MAV_MISSION_ACCEPTED",
      "MAV_MISSION_ERROR",
      "MAV_MISSION_UNSUPPORTED_FRAME",
      "MAV_MISSION_UNSUPPORTED",
      "MAV_MISSION_NO_SPACE",
      "MAV_MISSION_INVALID",
      "MAV_MISSION_INVALID_PARAM1",
      "MAV_MISSION_INVALID_PARAM2",
      "MAV_MISSION_INVALID_PARAM3",
      "MAV_MISSION_INVALID_PARAM4",
      "MAV_MISSION_INVALID_PARAM5_X",
      "MAV_MISSION_INVALID_PARAM6_Y",
      "MAV_MISSION_INVALID_PARAM7",
      "MAV_MISSION_INVALID_SEQUENCE",
      "MAV_MISSION_DENIED",
      "MAV_MISSION_OPERATION_CANCELLED",
  };
  if (result < sizeof(kNames) / sizeof(kNames[0])) return kNames[result];
  return "MAV_MISSION result " + std::to_string(result);
}

void MissionTransfer::Start(std::vector<MissionItemInt> items, uint8_t target_system,
                            uint8_t target_component, double now, Sender& sender,
                            const Send& send) {
  items_ = std::move(items);
  for (size_t i = 0; i < items_.size(); ++i) {
    items_[i].seq = static_cast<uint16_t>(i);
    items_[i].target_system = target_system;
    items_[i].target_component = target_component;
    items_[i].mission_type = mission_type_;
  }
  target_system_ = target_system;
  target_component_ = target_component;
  failure_.clear();
  resends_ = 0;
  started_at_ = now;
  finished_at_ = 0;
  restarts_ = 0;
  BeginUpload(now, sender, send);
}

void MissionTransfer::BeginUpload(double now, Sender& sender, const Send& send) {
  state_ = TransferState::kUploading;
  progress_ = -1;
  hinted_ = false;
  invalid_answers_ = 0;
  denials_ = 0;
  tries_ = 0;
  resent_ = 0;
  last_heard_ = now;
  SendCount(sender, send);
}

void MissionTransfer::SendCount(Sender& sender, const Send& send) {
  MissionCount count;
  count.count = static_cast<uint16_t>(items_.size());
  count.target_system = target_system_;
  count.target_component = target_component_;
  count.mission_type = mission_type_;
  send(sender.Encode(count));
}

void MissionTransfer::Fail(const std::string& why, double now) {
  state_ = TransferState::kFailed;
  failure_ = why;
  finished_at_ = now;
}

void MissionTransfer::StartReadBack(double now, Sender& sender, const Send& send) {
  state_ = TransferState::kReadingBack;
  count_mismatches_ = 0;
  progress_ = -1;
  tries_ = 0;
  resent_ = 0;
  last_heard_ = now;
  SendRequestList(sender, send);
}

void MissionTransfer::SendRequestList(Sender& sender, const Send& send) {
  MissionRequestList list;
  list.target_system = target_system_;
  list.target_component = target_component_;
  list.mission_type = mission_type_;
  send(sender.Encode(list));
}

void MissionTransfer::SendItem(uint16_t seq, Sender& sender, const Send& send) {
  send(sender.Encode(items_[seq]));
}

void MissionTransfer::RequestReadBack(uint16_t seq, Sender& sender, const Send& send) {
  MissionRequestInt request;
  request.seq = seq;
  request.target_system = target_system_;
  request.target_component = target_component_;
  request.mission_type = mission_type_;
  send(sender.Encode(request));
}

std::string MissionTransfer::Compare(const MissionItemInt& got) const {
  const MissionItemInt& want = items_[got.seq];
  // ArduPilot keeps item 0 of a mission as home and answers its own home there.
  if (mission_type_ == kMissionTypeMission && got.seq == 0) return "";
  auto same = [](float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  std::string what;
  if (got.command != want.command)
    what = "command";
  else if (got.frame != want.frame)
    what = "frame";
  else if (got.x != want.x || got.y != want.y)
    what = "position";
  else if (!same(got.z, want.z))
    what = "altitude";
  else if (!same(got.param1, want.param1) || !same(got.param2, want.param2) ||
           !same(got.param3, want.param3) || !same(got.param4, want.param4))
    what = "parameters";
  else if (got.autocontinue != want.autocontinue)
    what = "autocontinue";
  if (what.empty()) return "";
  return "read-back differs from the upload at item " + std::to_string(got.seq) + " (" + what + ")";
}

double MissionTransfer::timeout() const {
  if (srtt_ < 0) return timing_.timeout_s;
  const double rto = std::max(timing_.min_timeout_s, srtt_ + 4 * rttvar_) * std::pow(2.0, resent_);
  return std::min(timing_.timeout_s, rto);
}

void MissionTransfer::Answered(double now) {
  if (resent_ > 0) return;  // Karn: an answer to a resent request times nothing
  const double r = now - last_heard_;
  if (srtt_ < 0) {
    srtt_ = r;
    rttvar_ = r / 2;
  } else {
    rttvar_ = 0.75 * rttvar_ + 0.25 * std::abs(srtt_ - r);
    srtt_ = 0.875 * srtt_ + 0.125 * r;
  }
}

void MissionTransfer::OnFrame(const Frame& frame, double now, Sender& sender, const Send& send) {
  if (state_ != TransferState::kUploading && state_ != TransferState::kReadingBack) return;
  if (state_ == TransferState::kUploading) {
    uint16_t seq = 0;
    bool requested = false;
    MissionRequestInt request_int;
    MissionRequest request;
    if (Unpack(frame, &request_int) && request_int.mission_type == mission_type_) {
      seq = request_int.seq;
      requested = true;
    } else if (Unpack(frame, &request) && request.mission_type == mission_type_) {
      seq = request.seq;  // the float request: answered with the INT item all the same
      requested = true;
    }
    if (requested) {
      if (seq >= items_.size()) return;  // not ours (a stale request of another upload)
      // A repeated or reordered request is answered again: the vehicle asks what it lacks.
      if (static_cast<int>(seq) > progress_) {
        Answered(now);
        progress_ = seq;
      }
      hinted_ = false;
      last_heard_ = now;
      tries_ = 0;
      resent_ = 0;
      SendItem(seq, sender, send);
      return;
    }
    MissionAck ack;
    if (Unpack(frame, &ack) && ack.mission_type == mission_type_ &&
        ack.type == kMissionInvalidSequence) {
      // ArduPilot's answer to an item it did not ask for: it had item `progress_` (we sent it
      // again after its request for the next was lost), so it waits for the next one, as if
      // asked: sent at once. Once only until it asks for itself: a second such answer (to a
      // duplicate) is no new news, and the item taken as asked for goes again at the next
      // wait's end. Either way it is there: no retry is spent.
      if (++invalid_answers_ > kMaxInvalidAnswers) {
        Fail("the vehicle answered MAV_MISSION_INVALID_SEQUENCE " +
                 std::to_string(kMaxInvalidAnswers) + " times",
             now);
        return;
      }
      tries_ = 0;
      if (!hinted_ && progress_ >= 0 && progress_ + 1 < static_cast<int>(items_.size())) {
        ++progress_;
        hinted_ = true;
        last_heard_ = now;
        SendItem(static_cast<uint16_t>(progress_), sender, send);
      }
      return;
    }
    if (Unpack(frame, &ack) && ack.mission_type == mission_type_ && ack.type == kMissionDenied &&
        ++denials_ < 3) {
      // A refusal of a read-back sent before (answered late) looks the same as the vehicle's
      // refusal of this upload; only the vehicle's refuses again at each count we resend.
      return;
    }
    if (Unpack(frame, &ack) && ack.mission_type == mission_type_) {
      // An ack before the last item was asked for is a stale one (a duplicate of an earlier
      // transfer's) unless it is a refusal, which may come first (no space).
      if (ack.type == kMissionAccepted) {
        if (progress_ + 1 != static_cast<int>(items_.size())) return;
        Answered(now);
        StartReadBack(now, sender, send);
      } else {
        Fail("the vehicle refused the upload: " + MissionResultName(ack.type) +
                 (ack.type == kMissionNoSpace
                      ? " (" + std::to_string(items_.size()) + " items: more than it holds)"
                      : ""),
             now);
      }
    }
    return;
  }
  // Reading back.
  MissionAck denied;
  if (Unpack(frame, &denied) && denied.mission_type == mission_type_ &&
      denied.type == kMissionDenied) {
    // The vehicle refuses read-back while it takes an upload: a late copy of our
    // MISSION_COUNT began one. The upload is sent again from its count, then read back.
    if (restarts_ >= 2) {
      Fail(
          "read-back: the vehicle refused it (MAV_MISSION_DENIED) after the upload was sent "
          "again twice",
          now);
      return;
    }
    ++restarts_;
    ++resends_;
    BeginUpload(now, sender, send);
    return;
  }
  MissionCount count;
  if (Unpack(frame, &count) && count.mission_type == mission_type_ && progress_ == -1) {
    if (count.count != items_.size() && ++count_mismatches_ < 2) {
      // A late copy of an earlier read-back's count may come first: ask once more.
      SendRequestList(sender, send);
      last_heard_ = now;
      return;
    }
    if (count.count != items_.size() && restarts_ < 2) {
      // The vehicle does not hold this upload (a stale ACK of an earlier one was taken for
      // its own): upload it again.
      ++restarts_;
      ++resends_;
      BeginUpload(now, sender, send);
      return;
    }
    if (count.count != items_.size()) {
      Fail("read-back: the vehicle holds " + std::to_string(count.count) + " items, " +
               std::to_string(items_.size()) + " were sent",
           now);
      return;
    }
    Answered(now);
    progress_ = 0;
    tries_ = 0;
    resent_ = 0;
    last_heard_ = now;
    RequestReadBack(0, sender, send);
    return;
  }
  MissionItemInt item;
  if (Unpack(frame, &item) && item.mission_type == mission_type_ && progress_ >= 0 &&
      item.seq == progress_) {
    const std::string difference = Compare(item);
    if (!difference.empty()) {
      Fail(difference, now);
      return;
    }
    Answered(now);
    last_heard_ = now;
    tries_ = 0;
    resent_ = 0;
    if (++progress_ < static_cast<int>(items_.size())) {
      RequestReadBack(static_cast<uint16_t>(progress_), sender, send);
      return;
    }
    MissionAck done;
    done.target_system = target_system_;
    done.target_component = target_component_;
    done.type = kMissionAccepted;
    done.mission_type = mission_type_;
    send(sender.Encode(done));
    state_ = TransferState::kVerified;
    finished_at_ = now;
  }
}

void MissionTransfer::OnTick(double now, Sender& sender, const Send& send) {
  if (state_ != TransferState::kUploading && state_ != TransferState::kReadingBack) return;
  if (now - last_heard_ < timeout()) return;
  ++resent_;
  if (++tries_ > timing_.retries) {
    const std::string step =
        state_ == TransferState::kUploading
            ? (progress_ < 0 ? "MISSION_COUNT" : "item " + std::to_string(progress_))
            : (progress_ < 0 ? "MISSION_REQUEST_LIST"
                             : "read-back of item " + std::to_string(progress_));
    Fail("no answer to " + step + " after " + std::to_string(timing_.retries) + " retries", now);
    return;
  }
  ++resends_;
  last_heard_ = now;
  if (state_ == TransferState::kUploading && progress_ + 1 == static_cast<int>(items_.size()) &&
      tries_ > 2) {
    // Every item was asked for and the vehicle has gone quiet: its ACK was lost, or it never
    // took our last item. The read-back tells which.
    StartReadBack(now, sender, send);
    return;
  }
  if (state_ == TransferState::kUploading) {
    if (progress_ < 0) {
      SendCount(sender, send);
    } else {
      // The vehicle's request or our item was lost: send the item it last asked for again.
      SendItem(static_cast<uint16_t>(progress_), sender, send);
    }
  } else if (progress_ < 0) {
    SendRequestList(sender, send);
  } else {
    RequestReadBack(static_cast<uint16_t>(progress_), sender, send);
  }
}

}  // namespace lakewatch::mavlink
