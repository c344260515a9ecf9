#include "export/particle_ply.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

#include "base/atomic_file.h"
#include "base/regular_file.h"

namespace mpm {

static_assert(std::endian::native == std::endian::little,
              "particle PLY files are little-endian; big-endian hosts are not supported");
static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);

namespace {

// The header's first bytes are searched for end_header this far.
constexpr std::size_t kMaxHeaderBytes = 64 << 10;
// Records written or decoded per piece.
constexpr std::size_t kPieceBytes = 1 << 20;

constexpr std::string_view kFormatLine = "format binary_little_endian 1.0";
constexpr std::array<std::string_view, 3> kPositionLines = {
    "property float x", "property float y", "property float z"};
// The optional properties, in file order.
constexpr std::array<std::string_view, 5> kOptionalLines = {
    "property float vx", "property float vy", "property float vz", "property ushort material",
    "property ushort object"};

// Which properties a file has, and its record stride.
struct Layout {
  bool velocities = false, material = false, object = false;
  std::size_t stride() const { return 12 + (velocities ? 12 : 0) + (material ? 2 : 0) + (object ? 2 : 0); }
};

Layout LayoutOf(const ParticleFrameView& view) {
  return {!view.velocities.empty(), !view.material.empty(), !view.object.empty()};
}

// Writes the records [first, first + count) of `view` packed into `out` (count * stride bytes).
void PackRecords(const ParticleFrameView& view, const Layout& layout, std::size_t first,
                 std::size_t count, char* out) {
  for (std::size_t i = first; i < first + count; ++i) {
    std::memcpy(out, &view.positions[3 * i], 12);
    out += 12;
    if (layout.velocities) {
      std::memcpy(out, &view.velocities[3 * i], 12);
      out += 12;
    }
    if (layout.material) {
      std::memcpy(out, &view.material[i], 2);
      out += 2;
    }
    if (layout.object) {
      std::memcpy(out, &view.object[i], 2);
      out += 2;
    }
  }
}

// Reads `count` packed records from `in` into the arrays of *frame from record `first` on.
void UnpackRecords(const char* in, const Layout& layout, std::size_t first, std::size_t count,
                   ParticleFrame* frame) {
  for (std::size_t i = first; i < first + count; ++i) {
    std::memcpy(&frame->positions[3 * i], in, 12);
    in += 12;
    if (layout.velocities) {
      std::memcpy(&frame->velocities[3 * i], in, 12);
      in += 12;
    }
    if (layout.material) {
      std::memcpy(&frame->material[i], in, 2);
      in += 2;
    }
    if (layout.object) {
      std::memcpy(&frame->object[i], in, 2);
      in += 2;
    }
  }
}

// A parsed header: layout, vertex count and the header's size in bytes.
struct Header {
  Layout layout;
  std::uint64_t count = 0;
  std::size_t bytes = 0;
};

std::string Quoted(std::string_view line) {
  constexpr std::size_t kShown = 80;
  std::string out = "\"";
  for (char c : line.substr(0, kShown)) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
      out += '?';
    } else {
      out += c;
    }
  }
  return out + (line.size() > kShown ? "...\"" : "\"");
}

// Parses the header at the start of `head` (the file's first bytes).
Status ParseHeader(std::string_view head, std::string_view name, Header* header) {
  const std::string who(name);
  auto bad = [&](int line, const std::string& what) {
    return InvalidArgumentError(who + ": line " + std::to_string(line) + ": " + what);
  };
  // Header lines, comments skipped, with their 1-based line numbers.
  std::size_t at = 0;
  int line_number = 0;
  auto next = [&](std::string_view* line) {
    while (true) {
      const std::size_t end = head.find('\n', at);
      if (end == std::string_view::npos) return false;
      *line = head.substr(at, end - at);
      at = end + 1;
      ++line_number;
      if (line_number == 1 || !line->starts_with("comment")) return true;
    }
  };
  auto missing_end = [&] {
    return InvalidArgumentError(
        who + (head.size() >= kMaxHeaderBytes
                   ? ": no end_header in the first " + std::to_string(kMaxHeaderBytes) + " bytes"
                   : ": truncated header (no end_header)"));
  };
  std::string_view line;
  if (!head.starts_with("ply\n"))
    return InvalidArgumentError(who + ": not a PLY file (it does not start with \"ply\\n\")");
  next(&line);
  if (!next(&line)) return missing_end();
  if (line != kFormatLine) {
    return bad(line_number, "unsupported format " + Quoted(line) + ": expected \"" +
                                std::string(kFormatLine) + "\"");
  }
  if (!next(&line)) return missing_end();
  constexpr std::string_view kElement = "element vertex ";
  if (!line.starts_with(kElement)) {
    return bad(line_number, "expected \"element vertex <count>\", got " + Quoted(line));
  }
  const std::string_view digits = line.substr(kElement.size());
  // Decimal digits as std::to_string writes them: no leading zero (so that a file read back is
  // exactly the file written).
  if (digits.empty() || digits.size() > 18 || (digits.size() > 1 && digits[0] == '0') ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return bad(line_number, "bad vertex count " + Quoted(digits));
  }
  header->count = std::stoull(std::string(digits));
  for (std::string_view expected : kPositionLines) {
    if (!next(&line)) return missing_end();
    if (line != expected) {
      return bad(line_number, "expected \"" + std::string(expected) + "\", got " + Quoted(line));
    }
  }
  // The optional properties: a subsequence of kOptionalLines.
  std::size_t optional = 0;
  bool seen[kOptionalLines.size()] = {};
  while (true) {
    if (!next(&line)) return missing_end();
    if (line == "end_header") break;
    if (line.starts_with("element ")) {
      return bad(line_number, "unexpected " + Quoted(line) +
                                  ": only one element, \"vertex\", is supported");
    }
    while (optional < kOptionalLines.size() && kOptionalLines[optional] != line) ++optional;
    if (optional == kOptionalLines.size()) {
      return bad(line_number, "unexpected " + Quoted(line) +
                                  ": after x y z only \"float vx vy vz\", \"ushort material\" "
                                  "and \"ushort object\" may follow, in that order");
    }
    seen[optional++] = true;
  }
  if (seen[0] + seen[1] + seen[2] == 1 || seen[0] + seen[1] + seen[2] == 2)
    return bad(line_number, "velocity needs all of vx, vy and vz");
  header->layout = {seen[0], seen[3], seen[4]};
  header->bytes = at;
  return Status::Ok();
}

// kDataLoss unless the body after the header holds exactly count * stride bytes.
Status CheckBodySize(const Header& header, std::uint64_t file_bytes, std::string_view name) {
  const std::uint64_t stride = header.layout.stride();
  const std::uint64_t body = file_bytes - header.bytes;
  if (header.count <= body / stride && body == header.count * stride) return Status::Ok();
  const bool short_file = header.count > body / stride;
  std::string expected = std::to_string(header.bytes) + " + " + std::to_string(header.count) +
                         " * " + std::to_string(stride);
  return {StatusCode::kDataLoss,
          std::string(name) + (short_file ? ": truncated: " : ": trailing bytes: ") +
              "the header declares " + std::to_string(header.count) + " particles of " +
              std::to_string(stride) + " bytes, so the file should be " + expected +
              " bytes, and it is " + std::to_string(file_bytes)};
}

void Allocate(const Header& header, ParticleFrame* frame) {
  const std::size_t n = header.count;
  frame->positions.resize(3 * n);
  if (header.layout.velocities) frame->velocities.resize(3 * n);
  if (header.layout.material) frame->material.resize(n);
  if (header.layout.object) frame->object.resize(n);
}

}  // namespace

Status CheckParticleFrame(const ParticleFrameView& view) {
  if (view.positions.size() % 3 != 0) {
    return InvalidArgumentError("particle positions: " + std::to_string(view.positions.size()) +
                                " floats is not a multiple of 3");
  }
  const std::size_t n = view.size();
  auto check = [&](const char* what, std::size_t size, std::size_t per) {
    if (size == 0 || size == per * n) return Status::Ok();
    return InvalidArgumentError(std::string("particle ") + what + ": " + std::to_string(size) +
                                " values for " + std::to_string(n) + " particles (expected " +
                                std::to_string(per * n) + " or none)");
  };
  if (Status s = check("velocities", view.velocities.size(), 3); !s.ok()) return s;
  if (Status s = check("material ids", view.material.size(), 1); !s.ok()) return s;
  return check("object ids", view.object.size(), 1);
}

std::string ParticlePlyHeader(const ParticleFrameView& view) {
  const Layout layout = LayoutOf(view);
  std::string header = "ply\n" + std::string(kFormatLine) + "\nelement vertex " +
                       std::to_string(view.size()) + "\n";
  for (std::string_view line : kPositionLines) (header += line) += '\n';
  for (std::size_t i = 0; i < kOptionalLines.size(); ++i) {
    const bool present = i < 3 ? layout.velocities : i == 3 ? layout.material : layout.object;
    if (present) (header += kOptionalLines[i]) += '\n';
  }
  return header + "end_header\n";
}

std::size_t ParticlePlyStride(const ParticleFrameView& view) { return LayoutOf(view).stride(); }

Status EncodeParticlePly(const ParticleFrameView& view, std::string* bytes) {
  bytes->clear();
  if (Status s = CheckParticleFrame(view); !s.ok()) return s;
  const Layout layout = LayoutOf(view);
  *bytes = ParticlePlyHeader(view);
  const std::size_t header = bytes->size();
  bytes->resize(header + view.size() * layout.stride());
  PackRecords(view, layout, 0, view.size(), bytes->data() + header);
  return Status::Ok();
}

Status WriteParticlePly(const std::filesystem::path& path, const ParticleFrameView& view,
                        FileDigest* digest) {
  if (Status s = CheckParticleFrame(view); !s.ok()) {
    return {s.code(), "cannot write " + path.string() + ": " + s.message()};
  }
  const Layout layout = LayoutOf(view);
  AtomicFileWriter writer;
  if (Status s = writer.Open(path); !s.ok()) return s;
  if (Status s = writer.Append(ParticlePlyHeader(view)); !s.ok()) return s;
  const std::size_t per_piece = std::max<std::size_t>(1, kPieceBytes / layout.stride());
  std::string piece(std::min(per_piece, view.size()) * layout.stride(), '\0');
  for (std::size_t first = 0; first < view.size(); first += per_piece) {
    const std::size_t count = std::min(per_piece, view.size() - first);
    PackRecords(view, layout, first, count, piece.data());
    if (Status s = writer.Append(std::string_view(piece.data(), count * layout.stride())); !s.ok())
      return s;
  }
  return writer.Commit(digest);
}

Status DecodeParticlePly(std::string_view bytes, std::string_view name, ParticleFrame* frame) {
  *frame = ParticleFrame();
  Header header;
  if (Status s = ParseHeader(bytes.substr(0, kMaxHeaderBytes), name, &header); !s.ok()) return s;
  if (Status s = CheckBodySize(header, bytes.size(), name); !s.ok()) return s;
  Allocate(header, frame);
  UnpackRecords(bytes.data() + header.bytes, header.layout, 0, header.count, frame);
  return Status::Ok();
}

Status ReadParticlePly(const std::filesystem::path& path, ParticleFrame* frame) {
  namespace fs = std::filesystem;
  *frame = ParticleFrame();
  const std::string name = path.string();
  if (Status s = CheckRegularFile(path, "particle file"); !s.ok()) return s;
  std::error_code error;
  const std::uintmax_t file_bytes = fs::file_size(path, error);
  if (error) return InternalError("cannot read " + name + ": " + error.message());
  std::ifstream in(path, std::ios::binary);
  std::string head(std::min<std::uintmax_t>(file_bytes, kMaxHeaderBytes), '\0');
  if (!in.read(head.data(), static_cast<std::streamsize>(head.size())))
    return InternalError("cannot read " + name);
  Header header;
  if (Status s = ParseHeader(head, name, &header); !s.ok()) return s;
  if (Status s = CheckBodySize(header, file_bytes, name); !s.ok()) return s;

  // The body, a piece at a time, from just after the header.
  Allocate(header, frame);
  const std::size_t stride = header.layout.stride();
  const std::size_t per_piece = std::max<std::size_t>(1, kPieceBytes / stride);
  std::string piece(std::min<std::size_t>(per_piece, header.count) * stride, '\0');
  in.seekg(static_cast<std::streamoff>(header.bytes));
  for (std::size_t first = 0; first < header.count; first += per_piece) {
    const std::size_t count = std::min<std::size_t>(per_piece, header.count - first);
    if (!in.read(piece.data(), static_cast<std::streamsize>(count * stride))) {
      *frame = ParticleFrame();
      return {StatusCode::kDataLoss, "cannot read " + name + ": it changed while being read"};
    }
    UnpackRecords(piece.data(), header.layout, first, count, frame);
  }
  return Status::Ok();
}

}  // namespace mpm
