// Telemetry logs (.tlog), the format QGroundControl, Mission Planner and MAVProxy write and
// read: each MAVLink packet as it crossed the link, preceded by its time as a big-endian
// uint64 of microseconds since the Unix epoch. A link logs both directions into one file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace lakewatch::mavlink {

struct TlogRecord {
  uint64_t time_us = 0;
  std::vector<uint8_t> packet;  // one whole MAVLink 2 (or 1) frame
};

// Appends records to a file; every record is flushed, so a crash loses at most the one being
// written (and a reader stops at a torn last record).
class TlogWriter {
 public:
  TlogWriter() = default;
  ~TlogWriter();
  TlogWriter(const TlogWriter&) = delete;
  TlogWriter& operator=(const TlogWriter&) = delete;
  // False when the file cannot be opened (error() says why).
  bool Open(const std::string& path);
  void Append(uint64_t time_us, const uint8_t* packet, size_t n);
  const std::string& error() const { return error_; }
  uint64_t records() const { return records_; }

 private:
  std::FILE* file_ = nullptr;
  std::string error_;
  uint64_t records_ = 0;
};

// Every whole record of a .tlog's bytes, in order; a torn last record is left out. Bytes
// that are not a record (a file of another kind) end the reading: `error` says where.
std::vector<TlogRecord> ReadTlog(const std::string& bytes, std::string* error);

}  // namespace lakewatch::mavlink
