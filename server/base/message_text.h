// How error messages show the values they echo: long strings capped, integers as integers.
//
// A value taken from a request (a name, a format, a label key) can be arbitrarily long; the
// message that echoes it must stay far below gRPC's metadata limit (8 KiB by default).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>

namespace mpm {

// Bytes of an echoed value kept in a message.
inline constexpr std::size_t kMaxEchoedBytes = 64;

// `value` as a message shows it: the first kMaxEchoedBytes bytes (cut at a UTF-8 character
// boundary), then "... (N characters)" with N its full length in bytes, when longer. Control
// characters (a newline would start a new problem line) become '?'.
std::string CapEcho(std::string_view value);

// `x` for a message: an integer-valued double with |x| < 2^53 as an integer ("4294967295",
// not "4.29497e+09"); others as std::ostream prints them (6 significant digits).
std::string FormatNumber(double x);

// `values` for a message, each as FormatNumber writes it, separated by spaces ("0.5 -1 2"): a
// point or a box corner, e.g. FormatNumbers({v.data(), 3}) for an Eigen vector.
std::string FormatNumbers(std::span<const double> values);

}  // namespace mpm
