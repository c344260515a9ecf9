// One frame from its pieces as StreamFrames sends them: a header, data chunks in order (at
// most 1 MiB each from the daemon; any size is taken), and an end marker with the size and
// CRC-32 of all the data. Checks the sizes and the CRC-32 before decoding the frame
// (frame_codec.h). Plain structs in: wire/frame_proto.h feeds it v1::FrameChunk messages.
#pragma once

#include <string>
#include <string_view>

#include "base/status.h"
#include "frame/frame.h"
#include "wire/frame_header.h"

namespace mpm {

class FrameAssembler {
 public:
  // Starts a frame. INTERNAL between a header and its end. Memory follows the data received,
  // not header.total_bytes (a header may announce any size).
  Status Begin(const FrameHeader& header);
  // Appends the next data chunk. INTERNAL outside a frame; DATA_LOSS past header.total_bytes.
  Status Append(std::string_view data);
  // Ends the frame and decodes it into *frame (a null `frame`: checks only, header() and data()
  // hold the frame). INTERNAL outside a frame; DATA_LOSS when the data is not
  // header.total_bytes = end.total_bytes bytes long or its CRC-32 is not end.crc32, and
  // DecodeFrame's errors. The next frame may begin after it, whatever it returned.
  Status End(const FrameEnd& end, Frame* frame);

  // True between a header and its end (a frame cut short by a broken stream).
  bool in_frame() const { return in_frame_; }
  // The header and data of the current frame, or of the last one after End.
  const FrameHeader& header() const { return header_; }
  const std::string& data() const { return data_; }

 private:
  FrameHeader header_;
  std::string data_;
  bool in_frame_ = false;
};

}  // namespace mpm
