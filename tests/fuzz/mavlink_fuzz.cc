// Bytes from a boat (a datagram of the field link, or a .tlog): the MAVLink frame parser finds
// frames with good checksums, each re-encodes to a frame that parses the same; every message
// the link knows unpacks and packs back to the payload it came in; the boat's link takes them
// without a crash; and a .tlog of the same bytes replays into finite readings.
#include <cmath>

#include "fuzz/fuzz_target.h"
#include "link/tlog_replay.h"
#include "link/vehicle_link.h"
#include "mavlink/frame.h"
#include "mavlink/messages.h"

using namespace lakewatch;
using namespace lakewatch::mavlink;

namespace {

// Unpacks `f` as M when it is one, and packs it back: the payload again, zero-extended.
template <typename M>
void RoundTrip(const Frame& f) {
  M m;
  if (!Unpack(f, &m)) return;
  std::vector<uint8_t> want = f.payload;
  want.resize(M::kLength, 0);
  fuzz::Require(Pack(m) == want, "a message packs back to the payload it came in");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FrameParser parser;
  std::vector<Frame> frames;
  parser.Feed(data, size, &frames);
  for (const Frame& f : frames) {
    fuzz::Require(f.payload.size() <= 255, "a payload of at most 255 bytes");
    const int extra = CrcExtraOf(f.message_id);
    fuzz::Require(extra >= 0, "only frames of known messages come out");
    FrameParser again;
    std::vector<Frame> back;
    const std::vector<uint8_t> bytes = EncodeFrame(f, static_cast<uint8_t>(extra));
    again.Feed(bytes.data(), bytes.size(), &back);
    fuzz::Require(back.size() == 1 && back[0].message_id == f.message_id &&
                      back[0].sequence == f.sequence && back[0].system == f.system,
                  "a frame re-encoded parses the same");
    RoundTrip<Heartbeat>(f);
    RoundTrip<GlobalPositionInt>(f);
    RoundTrip<MissionRequest>(f);
    RoundTrip<MissionCurrent>(f);
    RoundTrip<MissionRequestList>(f);
    RoundTrip<MissionCount>(f);
    RoundTrip<MissionClearAll>(f);
    RoundTrip<MissionItemReached>(f);
    RoundTrip<MissionAck>(f);
    RoundTrip<MissionRequestInt>(f);
    RoundTrip<MissionItemInt>(f);
    RoundTrip<CommandLong>(f);
    RoundTrip<CommandAck>(f);
    // SYS_STATUS keeps only the battery's fields, NAMED_VALUE_FLOAT's name only up to a NUL:
    // neither packs back byte for byte.
    SysStatus status;
    NamedValueFloat value;
    (void)Unpack(f, &status);
    if (Unpack(f, &value)) fuzz::Require(value.name.size() <= 10, "a name of 10 bytes at most");
  }
  // The boat's side of the link: a datagram of these bytes, then time for its retries.
  VehicleLink link(LinkVehicleSpec{"alpha", "udp:127.0.0.1:9", "CONC"}, TransferTiming{});
  const auto nothing_sent = [](const std::vector<uint8_t>&) {};
  link.OnBytes(data, size, 1.0, nothing_sent);
  link.Tick(5.0, 2.0, LinkLossPolicy::kHold, nothing_sent);
  for (const LinkReading& r : link.TakeReadings())
    fuzz::Require(std::isfinite(r.value), "a reading taken is finite");
  // The same bytes as a .tlog.
  Result<TlogReplay> replay = ReplayTlog(fuzz::Text(data, size), "CONC");
  if (replay.ok())
    for (const LinkReading& r : replay.value().readings)
      fuzz::Require(std::isfinite(r.value) && std::isfinite(r.position.lon),
                    "a replayed reading is finite");
  return 0;
}
