#include "base/message_text.h"

#include <cmath>
#include <cstdint>
#include <sstream>

namespace mpm {

std::string CapEcho(std::string_view value) {
  std::size_t keep = value.size();
  if (keep > kMaxEchoedBytes) {
    keep = kMaxEchoedBytes;
    // Back off over UTF-8 continuation bytes (10xxxxxx) so no character is cut in two.
    while (keep > 0 && (static_cast<unsigned char>(value[keep]) & 0xC0) == 0x80) --keep;
  }
  std::string out(value.substr(0, keep));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) c = '?';
  if (keep < value.size()) out += "... (" + std::to_string(value.size()) + " characters)";
  return out;
}

std::string FormatNumber(double x) {
  constexpr double kExactIntegers = 9007199254740992.0;  // 2^53
  if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < kExactIntegers)
    return std::to_string(static_cast<std::int64_t>(x));
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string FormatNumbers(std::span<const double> values) {
  std::string out;
  for (const double x : values) out += (out.empty() ? "" : " ") + FormatNumber(x);
  return out;
}

}  // namespace mpm
