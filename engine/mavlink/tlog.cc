#include "mavlink/tlog.h"

#include <cerrno>
#include <cstring>

#include "mavlink/frame.h"

namespace lakewatch::mavlink {

TlogWriter::~TlogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

bool TlogWriter::Open(const std::string& path) {
  file_ = std::fopen(path.c_str(), "ab");
  if (file_ == nullptr) {
    error_ = path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

void TlogWriter::Append(uint64_t time_us, const uint8_t* packet, size_t n) {
  if (file_ == nullptr) return;
  uint8_t stamp[8];
  for (int i = 0; i < 8; ++i) stamp[i] = static_cast<uint8_t>(time_us >> (56 - 8 * i));
  if (std::fwrite(stamp, 1, 8, file_) != 8 || std::fwrite(packet, 1, n, file_) != n ||
      std::fflush(file_) != 0) {
    error_ = std::string("writing the link's log: ") + std::strerror(errno);
    return;
  }
  ++records_;
}

std::vector<TlogRecord> ReadTlog(const std::string& bytes, std::string* error) {
  std::vector<TlogRecord> records;
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  size_t at = 0;
  error->clear();
  while (bytes.size() - at >= 8 + 2) {
    uint64_t time_us = 0;
    for (int i = 0; i < 8; ++i) time_us = (time_us << 8) | data[at + i];
    const uint8_t magic = data[at + 8];
    const size_t length = data[at + 9];
    size_t total = 0;
    if (magic == kMagicV2) {
      if (bytes.size() - at < 8 + 3) break;
      const bool is_signed = (data[at + 10] & kFlagSigned) != 0;
      total = kHeaderBytes + length + 2 + (is_signed ? kSignatureBytes : 0);
    } else if (magic == kMagicV1) {
      total = 6 + length + 2;
    } else {
      *error = "not a MAVLink telemetry log: byte " + std::to_string(at + 8) +
               " should start a packet (0xFD or 0xFE)";
      break;
    }
    if (bytes.size() - at - 8 < total) break;  // torn last record
    TlogRecord record;
    record.time_us = time_us;
    record.packet.assign(data + at + 8, data + at + 8 + total);
    records.push_back(std::move(record));
    at += 8 + total;
  }
  return records;
}

}  // namespace lakewatch::mavlink
