// Fuzz target: a particle PLY file (export/particle_ply.h) through DecodeParticlePly (bytes) and
// ReadParticlePly (the same bytes as a file, read a piece at a time). Both must agree; a file
// they accept is consistent (CheckParticleFrame) and, without comment lines, exactly what
// EncodeParticlePly writes for the frame read. Input: the file's bytes.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "export/particle_ply.h"
#include "fuzz/fuzz_check.h"

namespace {

// One scratch file per process, removed at exit: in /dev/shm where there is one (a file on disk
// makes the target ten times slower), else in $TMPDIR or /tmp.
const std::filesystem::path& ScratchFile() {
  static const std::filesystem::path path = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string dir = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
    if (access("/dev/shm", W_OK) == 0) dir = "/dev/shm";
    std::string name = dir + "/particle_ply_fuzz.XXXXXX";
    const int fd = mkstemp(name.data());
    FUZZ_CHECK(fd >= 0);
    close(fd);
    std::atexit([] { std::filesystem::remove(ScratchFile()); });
    return std::filesystem::path(name);
  }();
  return path;
}

bool SameFrame(const mpm::ParticleFrame& a, const mpm::ParticleFrame& b) {
  auto same = [](const auto& x, const auto& y) {
    return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
  };
  return same(a.positions, b.positions) && same(a.velocities, b.velocities) &&
         same(a.material, b.material) && same(a.object, b.object);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mpm;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  ParticleFrame decoded;
  const Status decode = DecodeParticlePly(bytes, ScratchFile().string(), &decoded);

  {
    std::ofstream out(ScratchFile(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    FUZZ_CHECK(out.good());
  }
  ParticleFrame read;
  const Status file = ReadParticlePly(ScratchFile(), &read);
  FUZZ_CHECK(decode.code() == file.code());
  FUZZ_CHECK(decode.message() == file.message());
  FUZZ_CHECK(SameFrame(decoded, read));
  if (!decode.ok()) {
    FUZZ_CHECK(decoded.positions.empty());
    return 0;
  }

  FUZZ_CHECK(CheckParticleFrame(decoded.view()).ok());
  std::string encoded;
  FUZZ_CHECK(EncodeParticlePly(decoded.view(), &encoded).ok());
  if (bytes.find("comment") == std::string_view::npos) FUZZ_CHECK(encoded == bytes);
  return 0;
}
