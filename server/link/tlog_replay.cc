#include "link/tlog_replay.h"

#include "mavlink/tlog.h"

namespace lakewatch {

Result<TlogReplay> ReplayTlog(const std::string& bytes, const std::string& sensor) {
  std::string error;
  const std::vector<mavlink::TlogRecord> records = mavlink::ReadTlog(bytes, &error);
  if (records.empty())
    return Status::InvalidArgument("tlog: no MAVLink record in it" +
                                   (error.empty() ? std::string() : " (" + error + ")"));
  VehicleLink link(LinkVehicleSpec{"replay", "", sensor}, mavlink::TransferTiming{});
  const auto nothing_sent = [](const std::vector<uint8_t>&) {};
  TlogReplay replay;
  for (const mavlink::TlogRecord& r : records) {
    link.OnBytes(r.packet.data(), r.packet.size(), static_cast<double>(r.time_us) / 1e6,
                 nothing_sent);
    ++replay.records;
  }
  replay.readings = link.TakeReadings();
  replay.torn = error;
  return replay;
}

}  // namespace lakewatch
