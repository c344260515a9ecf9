#include "service/request_parse.h"

#include <cstdint>
#include <map>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/stubs/common.h>
#include <google/protobuf/wire_format_lite.h>
#include <grpcpp/support/proto_buffer_reader.h>

namespace mpm {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::FileDescriptor;
using google::protobuf::io::CodedInputStream;
using google::protobuf::internal::WireFormatLite;

constexpr int kMaxDepth = 100;  // protobuf's default recursion limit

// "scene.objects[2]" + a field of it: "scene.objects[2].name", "scene.objects[2].(field 12)".
std::string FieldPath(const std::string& path, const FieldDescriptor* field, int number) {
  return path + (path.empty() ? "" : ".") + (field ? field->name() : "(field " + std::to_string(number) + ")");
}

// The first problem of the `type` message that `in` holds up to its current limit, as
// "<field path>: what" ("" when there is none to be found). Diagnosis only: ParseRequest has
// already learnt from protobuf itself that the bytes do not parse.
std::string FirstProblem(const Descriptor& type, const std::string& path, int depth, CodedInputStream* in) {
  std::map<int, int> elements;  // repeated fields: elements seen so far
  const std::string here = path.empty() ? "" : path + ": ";
  while (true) {
    const int offset = in->CurrentPosition();
    const std::uint32_t tag = in->ReadTag();
    if (tag == 0)
      return in->BytesUntilLimit() == 0 ? "" : here + "byte " + std::to_string(offset) + ": invalid field tag";
    const int number = WireFormatLite::GetTagFieldNumber(tag);
    const FieldDescriptor* field = type.FindFieldByNumber(number);
    std::string name = FieldPath(path, field, number);
    if (field && field->is_repeated()) name += "[" + std::to_string(elements[number]++) + "]";
    std::uint64_t scalar = 0;
    std::uint32_t length = 0;
    switch (WireFormatLite::GetTagWireType(tag)) {
      case WireFormatLite::WIRETYPE_VARINT:
        if (!in->ReadVarint64(&scalar)) return name + ": varint cut short";
        break;
      case WireFormatLite::WIRETYPE_FIXED64:
        if (!in->ReadLittleEndian64(&scalar)) return name + ": 8-byte value cut short";
        break;
      case WireFormatLite::WIRETYPE_FIXED32:
        if (!in->ReadLittleEndian32(&length)) return name + ": 4-byte value cut short";
        break;
      case WireFormatLite::WIRETYPE_START_GROUP:
        if (!WireFormatLite::SkipField(in, tag)) return name + ": group not closed or nested too deeply";
        break;
      case WireFormatLite::WIRETYPE_LENGTH_DELIMITED: {
        if (!in->ReadVarint32(&length)) return name + ": length cut short";
        const int left = in->BytesUntilLimit();
        if (length > static_cast<std::uint32_t>(left))
          return name + ": " + std::to_string(length) + " bytes long but " + std::to_string(left) +
                 " left (cut short?)";
        if (field && field->type() == FieldDescriptor::TYPE_MESSAGE) {
          if (depth + 1 >= kMaxDepth) return name + ": messages nested more than 100 deep";
          const CodedInputStream::Limit limit = in->PushLimit(static_cast<int>(length));
          if (std::string problem = FirstProblem(*field->message_type(), name, depth + 1, in); !problem.empty())
            return problem;
          in->PopLimit(limit);
        } else if (field && field->type() == FieldDescriptor::TYPE_STRING &&
                   field->file()->syntax() == FileDescriptor::SYNTAX_PROTO3) {
          std::string text;
          in->ReadString(&text, static_cast<int>(length));
          if (!google::protobuf::internal::IsStructurallyValidUTF8(text))
            return name + ": invalid UTF-8 in a string field";
        } else {
          in->Skip(static_cast<int>(length));
        }
        break;
      }
      default:  // an end-group tag outside a group, or wire type 6 or 7
        return here + "byte " + std::to_string(offset) + ": invalid wire type " +
               std::to_string(WireFormatLite::GetTagWireType(tag)) + " (field " + std::to_string(number) + ")";
    }
  }
}

}  // namespace

Status ParseRequest(const grpc::ByteBuffer& bytes, google::protobuf::Message* request) {
  auto& buffer = const_cast<grpc::ByteBuffer&>(bytes);  // the readers only read it
  if (bytes.Valid()) {
    grpc::ProtoBufferReader reader(&buffer);
    if (reader.status().ok() && request->ParseFromZeroCopyStream(&reader)) return Status::Ok();
  }
  std::string data;
  std::vector<grpc::Slice> slices;
  if (bytes.Valid() && buffer.Dump(&slices).ok())
    for (const grpc::Slice& s : slices) data.append(reinterpret_cast<const char*>(s.begin()), s.size());
  CodedInputStream in(reinterpret_cast<const std::uint8_t*>(data.data()), static_cast<int>(data.size()));
  in.PushLimit(static_cast<int>(data.size()));
  std::string problem = FirstProblem(*request->GetDescriptor(), "", 0, &in);
  if (problem.empty()) problem = bytes.Valid() ? "not a valid encoding of it" : "no message";
  return InvalidArgumentError("request: cannot parse " + request->GetDescriptor()->full_name() + " (" +
                              std::to_string(data.size()) + " bytes): " + problem);
}

}  // namespace mpm
