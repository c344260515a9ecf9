// What the C++ benches share: the median of a sample and the "cpu: <model>" line, so that every
// figure they print says which machine gave it.
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

namespace mpm::bench {

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// "cpu: <lscpu's model name>".
inline void PrintCpuModel() {
  FILE* f = popen("lscpu 2>/dev/null", "r");
  char line[512];
  while (f != nullptr && std::fgets(line, sizeof line, f) != nullptr)
    if (std::strncmp(line, "Model name:", 11) == 0) std::printf("cpu: %s", line + 11 + std::strspn(line + 11, " "));
  if (f != nullptr) pclose(f);
}

}  // namespace mpm::bench
