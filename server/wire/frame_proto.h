// The one place where the wire's structs (frame_header.h) meet the generated mpm.v1 messages:
// FrameHeader and FrameEnd in both directions, and FrameChunk messages into a FrameAssembler.
// The service, mpmctl and the tests all convert here; mpm_wire itself stays free of proto
// types (so that it can be fuzzed and tested alone), this file is its own target,
// mpm_wire_proto.
#pragma once

#include "base/status.h"
#include "frame/frame.h"
#include "mpm/v1/simulation.pb.h"
#include "wire/frame_assembler.h"
#include "wire/frame_header.h"

namespace mpm {

// Field for field. quantization_scale is set only for uint16 positions; section kinds and
// dtypes pass as their numbers (a newer daemon's kinds survive the trip).
void ToProto(const FrameHeader& header, v1::FrameHeader* out);
void FromProto(const v1::FrameHeader& header, FrameHeader* out);
void ToProto(const FrameEnd& end, v1::FrameEnd* out);
void FromProto(const v1::FrameEnd& end, FrameEnd* out);

// Feeds one StreamFrames chunk to `assembler` (header: Begin, data: Append, end: End). *done
// becomes true when `frame` holds a complete, verified frame (a null `frame`: when the
// assembler's header() and data() do, undecoded). INTERNAL for an empty chunk;
// the assembler's errors otherwise.
Status AddChunk(const v1::FrameChunk& chunk, FrameAssembler* assembler, Frame* frame, bool* done);

}  // namespace mpm
