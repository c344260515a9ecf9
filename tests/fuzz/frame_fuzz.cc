// Fuzz target: a StreamFrames response as mpmctl reads it from the wire: FrameChunk messages
// (header, data, end) through AddChunk (wire/frame_proto.h) into a FrameAssembler, which checks
// sizes and CRC-32 and decodes (wire/frame_codec.h). Input: length-delimited serialized
// mpm.v1.FrameChunk messages (protobuf's delimited format: varint size, message), as
// fuzz_corpus writes them. An end chunk with crc32 0 gets the CRC-32 of the data received, so
// that mutated data still reaches the decoder.
#include <cstddef>
#include <cstdint>

#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/delimited_message_util.h>

#include "base/checksum.h"
#include "fuzz/fuzz_check.h"
#include "wire/frame_proto.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mpm;
  google::protobuf::io::ArrayInputStream input(data, static_cast<int>(size));
  FrameAssembler assembler;
  v1::FrameChunk chunk;
  bool clean_eof = false;
  while (google::protobuf::util::ParseDelimitedFromZeroCopyStream(&chunk, &input, &clean_eof)) {
    if (chunk.has_end() && chunk.end().crc32() == 0)
      chunk.mutable_end()->set_crc32(Crc32(0, assembler.data()));
    Frame frame;
    bool done = false;
    const Status s = AddChunk(chunk, &assembler, &frame, &done);
    FUZZ_CHECK(!done || s.ok());
    if (done) FUZZ_CHECK(frame.index == assembler.header().index);
  }
  return 0;
}
