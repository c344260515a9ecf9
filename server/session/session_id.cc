#include "session/session_id.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <random>

namespace mpm {
namespace {

constexpr std::size_t kRandomDigits = 12;  // 48 random bits

bool NodeChar(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; }
bool HexDigit(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }

bool ValidNode(const std::string& node) {
  return !node.empty() && node.size() <= kMaxNodeIdLength && node.front() != '-' &&
         node.back() != '-' && std::all_of(node.begin(), node.end(), NodeChar);
}

}  // namespace

Status CheckNodeId(const std::string& node, const std::string& flag) {
  if (ValidNode(node)) return Status::Ok();
  return InvalidArgumentError(flag + ": \"" + node + "\" is not a node id: 1 to " +
                              std::to_string(kMaxNodeIdLength) +
                              " characters of a-z, 0-9 and '-', not starting or ending with '-'");
}

std::string NodeIdFromHostName(const std::string& host) {
  std::string node = host.substr(0, host.find('.'));
  for (char& c : node) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (!NodeChar(c)) c = '-';
  }
  node.resize(std::min(node.size(), kMaxNodeIdLength));
  const auto first = node.find_first_not_of('-');
  if (first == std::string::npos) return "node";
  return node.substr(first, node.find_last_not_of('-') - first + 1);
}

std::string DefaultNodeId() {
  char host[256] = {};
  if (gethostname(host, sizeof(host) - 1) != 0) return "node";
  return NodeIdFromHostName(host);
}

std::string NewSessionId(const std::string& node) {
  static std::mt19937_64 rng{std::random_device{}()};
  static std::mutex mu;
  unsigned long long bits;
  {
    std::lock_guard lock(mu);
    bits = rng() & 0xffffffffffffULL;
  }
  char random[kRandomDigits + 1];
  std::snprintf(random, sizeof(random), "%012llx", bits);
  return node.empty() ? "s-" + std::string(random) : "s-" + node + "-" + random;
}

std::string SessionIdNode(const std::string& id) {
  // "s-" + node + "-" + 12 hex: the shortest is "s-a-" + 12 digits.
  if (id.size() < 4 + kRandomDigits || id.compare(0, 2, "s-") != 0) return "";
  const std::size_t dash = id.size() - kRandomDigits - 1;
  if (id[dash] != '-' || !std::all_of(id.begin() + dash + 1, id.end(), HexDigit)) return "";
  std::string node = id.substr(2, dash - 2);
  return ValidNode(node) ? node : "";
}

std::string ForeignSessionMessage(const std::string& id, const std::string& node) {
  return "session " + id + " belongs to node " + node + ", which is not reachable through this front";
}

}  // namespace mpm
