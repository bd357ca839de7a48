// MAVLink v2 framing (docs/field-link.md): the bytes on the wire of one message, its CRC, and
// a parser that finds whole frames in a stream of datagrams. The payload's meaning is in
// messages.h; this file knows only lengths, sequence numbers, ids and checksums.
//
// A v2 frame: 0xFD, payload length, incompatibility flags, compatibility flags, sequence,
// system id, component id, message id (3 bytes, little-endian), the payload with its
// trailing zero bytes cut (at least one byte kept), then CRC-16/MCRF4XX (polynomial 0x1021
// reflected, initial 0xFFFF) over every byte after 0xFD and then the message's CRC_EXTRA
// byte, little-endian; with incompatibility flag 0x01, a 13-byte signature follows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lakewatch::mavlink {

constexpr uint8_t kMagicV2 = 0xFD;
constexpr uint8_t kMagicV1 = 0xFE;
constexpr uint8_t kFlagSigned = 0x01;
constexpr size_t kHeaderBytes = 10;  // magic to message id
constexpr size_t kSignatureBytes = 13;

// CRC-16/MCRF4XX (the X.25 accumulate of the MAVLink reference), continuing from `crc`.
uint16_t Crc16(const uint8_t* bytes, size_t n, uint16_t crc = 0xFFFF);

struct Frame {
  uint8_t sequence = 0;
  uint8_t system = 0;
  uint8_t component = 0;
  uint32_t message_id = 0;
  // As sent, trailing zeros cut; a decoder zero-extends it to the message's length.
  std::vector<uint8_t> payload;
};

// The frame's bytes, its payload truncated (trailing zeros cut, at least one byte kept).
std::vector<uint8_t> EncodeFrame(const Frame& frame, uint8_t crc_extra);

// The CRC_EXTRA of the messages this link knows (messages.h), -1 for any other.
int CrcExtraOf(uint32_t message_id);

struct ParserCounts {
  uint64_t frames = 0;        // whole frames with a good checksum
  uint64_t bad_checksum = 0;  // dropped
  uint64_t unknown = 0;       // a message id this link does not know (its CRC unchecked)
  uint64_t v1 = 0;            // MAVLink 1 frames, skipped
  uint64_t skipped_bytes = 0;
};

// Finds frames in a byte stream (datagrams may hold several, or part of one): bytes before
// a magic are skipped, a frame whose checksum fails is dropped and the search resumes one
// byte after its magic, so a corrupted frame never hides the next.
class FrameParser {
 public:
  // Appends each whole, checked frame of `bytes` (and of what was left from before) to `out`.
  void Feed(const uint8_t* bytes, size_t n, std::vector<Frame>* out);
  const ParserCounts& counts() const { return counts_; }

 private:
  std::vector<uint8_t> pending_;
  ParserCounts counts_;
};

}  // namespace lakewatch::mavlink
