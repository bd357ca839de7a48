#include "mavlink/frame.h"

#include "mavlink/messages.h"

namespace lakewatch::mavlink {

uint16_t Crc16(const uint8_t* bytes, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) {
    uint8_t tmp = bytes[i] ^ static_cast<uint8_t>(crc & 0xFF);
    tmp ^= static_cast<uint8_t>(tmp << 4);
    crc = static_cast<uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

std::vector<uint8_t> EncodeFrame(const Frame& frame, uint8_t crc_extra) {
  size_t length = frame.payload.size();
  while (length > 1 && frame.payload[length - 1] == 0) --length;
  std::vector<uint8_t> out;
  out.reserve(kHeaderBytes + length + 2);
  out.push_back(kMagicV2);
  out.push_back(static_cast<uint8_t>(length));
  out.push_back(0);  // incompatibility flags: unsigned
  out.push_back(0);  // compatibility flags
  out.push_back(frame.sequence);
  out.push_back(frame.system);
  out.push_back(frame.component);
  out.push_back(static_cast<uint8_t>(frame.message_id & 0xFF));
  out.push_back(static_cast<uint8_t>((frame.message_id >> 8) & 0xFF));
  out.push_back(static_cast<uint8_t>((frame.message_id >> 16) & 0xFF));
  if (length == 0) {
    out.push_back(0);  // an all-empty payload still sends one byte
    out[1] = 1;
  } else {
    out.insert(out.end(), frame.payload.begin(), frame.payload.begin() + length);
  }
  uint16_t crc = Crc16(out.data() + 1, out.size() - 1);
  crc = Crc16(&crc_extra, 1, crc);
  out.push_back(static_cast<uint8_t>(crc & 0xFF));
  out.push_back(static_cast<uint8_t>(crc >> 8));
  return out;
}

void FrameParser::Feed(const uint8_t* bytes, size_t n, std::vector<Frame>* out) {
  pending_.insert(pending_.end(), bytes, bytes + n);
  size_t at = 0;
  while (at < pending_.size()) {
    const uint8_t magic = pending_[at];
    if (magic != kMagicV2 && magic != kMagicV1) {
      ++at;
      ++counts_.skipped_bytes;
      continue;
    }
    if (magic == kMagicV1) {
      // 0xFE, length, seq, sys, comp, id, payload, crc: skipped whole when it is all here.
      if (pending_.size() - at < 2) break;
      const size_t total = 6 + size_t{pending_[at + 1]} + 2;
      if (pending_.size() - at < total) break;
      ++counts_.v1;
      at += total;
      continue;
    }
    if (pending_.size() - at < kHeaderBytes) break;
    const size_t length = pending_[at + 1];
    const bool is_signed = (pending_[at + 2] & kFlagSigned) != 0;
    const size_t total = kHeaderBytes + length + 2 + (is_signed ? kSignatureBytes : 0);
    if (pending_.size() - at < total) break;
    const uint32_t id = uint32_t{pending_[at + 7]} | (uint32_t{pending_[at + 8]} << 8) |
                        (uint32_t{pending_[at + 9]} << 16);
    const int extra = CrcExtraOf(id);
    if (extra < 0) {
      // Not CRC-checkable here, so not trusted to be a frame: resync from the next byte (a
      // real one's bytes are scanned, and no corrupted header can swallow the next frame).
      ++counts_.unknown;
      ++at;
      continue;
    }
    const uint8_t extra_byte = static_cast<uint8_t>(extra);
    uint16_t crc = Crc16(pending_.data() + at + 1, kHeaderBytes - 1 + length);
    crc = Crc16(&extra_byte, 1, crc);
    const size_t crc_at = at + kHeaderBytes + length;
    const uint16_t sent = static_cast<uint16_t>(pending_[crc_at] | (pending_[crc_at + 1] << 8));
    if (crc != sent) {
      ++counts_.bad_checksum;
      ++at;  // resync from the next byte: this magic may have been payload
      continue;
    }
    Frame frame;
    frame.sequence = pending_[at + 4];
    frame.system = pending_[at + 5];
    frame.component = pending_[at + 6];
    frame.message_id = id;
    frame.payload.assign(pending_.begin() + static_cast<std::ptrdiff_t>(at + kHeaderBytes),
                         pending_.begin() + static_cast<std::ptrdiff_t>(crc_at));
    out->push_back(std::move(frame));
    ++counts_.frames;
    at += total;
  }
  // What is left is shorter than one frame (at most 280 bytes): the buffer never grows.
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace lakewatch::mavlink
