#include "wire/frame_assembler.h"

#include <algorithm>
#include <cstdint>

#include "base/checksum.h"
#include "wire/frame_codec.h"

namespace mpm {
namespace {

// Bytes reserved ahead of the data: total_bytes comes from the peer, so at most this much is
// taken on its word; a larger frame's buffer grows as its chunks arrive.
constexpr std::uint64_t kMaxReserve = 64 << 20;

}  // namespace

Status FrameAssembler::Begin(const FrameHeader& header) {
  if (in_frame_) return InternalError("frame header before the previous frame's end");
  header_ = header;
  data_.clear();
  data_.reserve(std::min(header_.total_bytes, kMaxReserve));
  in_frame_ = true;
  return Status::Ok();
}

Status FrameAssembler::Append(std::string_view data) {
  if (!in_frame_) return InternalError("frame data before a header");
  if (data_.size() + data.size() > header_.total_bytes) return FrameDataLoss(header_, "more data than announced");
  data_.append(data);
  return Status::Ok();
}

Status FrameAssembler::End(const FrameEnd& end, Frame* frame) {
  if (!in_frame_) return InternalError("frame end before a header");
  in_frame_ = false;
  if (data_.size() != end.total_bytes || data_.size() != header_.total_bytes)
    return FrameDataLoss(header_, "got " + std::to_string(data_.size()) + " bytes of " + std::to_string(end.total_bytes));
  if (Crc32(0, data_) != end.crc32) return FrameDataLoss(header_, "CRC-32 mismatch");
  return frame ? DecodeFrame(header_, data_, frame) : Status::Ok();
}

}  // namespace mpm
