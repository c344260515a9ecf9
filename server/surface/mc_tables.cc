#include "surface/mc_tables.h"

#include <cstdlib>
#include <cstdio>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mpm {
namespace {

using V3 = Eigen::Vector3d;

V3 CornerPos(int c) { return V3(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

// The two axes other than a, in increasing order.
void OtherAxes(int a, int* u, int* v) {
  *u = a == 0 ? 1 : 0;
  *v = a == 2 ? 1 : 2;
}

// Edge joining corners c0 and c1 (which differ in one coordinate).
int EdgeOf(int c0, int c1) {
  const int diff = c0 ^ c1;
  const int a = diff == 1 ? 0 : diff == 2 ? 1 : 2;
  const int lo = c0 & c1;
  int u, v;
  OtherAxes(a, &u, &v);
  return a * 4 + ((lo >> u) & 1) + 2 * ((lo >> v) & 1);
}

[[noreturn]] void Fail(const char* what, int mc_case) {
  std::fprintf(stderr, "mc_tables: %s in case %d\n", what, mc_case);
  std::abort();
}

McTables Generate() {
  McTables t{};
  V3 mid[12];
  int edge_faces[12][2];  // face id = axis * 2 + side
  for (int e = 0; e < 12; ++e) {
    const int a = e / 4;
    int u, v;
    OtherAxes(a, &u, &v);
    std::array<std::uint8_t, 3> o{0, 0, 0};
    o[u] = e & 1;
    o[v] = (e >> 1) & 1;
    t.edge_origin[e] = o;
    t.edge_axis[e] = static_cast<std::uint8_t>(a);
    mid[e] = V3(o[0], o[1], o[2]);
    mid[e](a) += 0.5;
    edge_faces[e][0] = u * 2 + o[u];
    edge_faces[e][1] = v * 2 + o[v];
  }
  auto share_face = [&](int e0, int e1) {
    for (int f0 : edge_faces[e0])
      for (int f1 : edge_faces[e1])
        if (f0 == f1) return true;
    return false;
  };

  for (int mc = 0; mc < 256; ++mc) {
    auto inside = [&](int c) { return (mc >> c) & 1; };
    int next[12], prev[12];
    for (int e = 0; e < 12; ++e) next[e] = prev[e] = -1;
    auto add_segment = [&](int e0, int e1, const V3& n, const V3& inside_ref) {
      // Orient so that n x (q - p) points away from the inside (see the header).
      const V3 m = n.cross(mid[e1] - mid[e0]);
      if (m.dot(inside_ref - mid[e0]) > 0) std::swap(e0, e1);
      if (next[e0] >= 0 || prev[e1] >= 0) Fail("edge on two segments", mc);
      next[e0] = e1;
      prev[e1] = e0;
    };

    // Segments on each face: corners in cyclic order, face edge i joins corners i and i + 1.
    for (int a = 0; a < 3; ++a) {
      int u, v;
      OtherAxes(a, &u, &v);
      for (int s = 0; s < 2; ++s) {
        const int corners[4] = {s << a, (s << a) | (1 << u), (s << a) | (1 << u) | (1 << v),
                                (s << a) | (1 << v)};
        V3 n = V3::Zero();
        n(a) = s ? 1 : -1;
        int edges[4], crossed[4], num_crossed = 0, num_inside = 0;
        V3 inside_sum = V3::Zero();
        for (int i = 0; i < 4; ++i) {
          edges[i] = EdgeOf(corners[i], corners[(i + 1) % 4]);
          if (inside(corners[i]) != inside(corners[(i + 1) % 4])) crossed[num_crossed++] = edges[i];
          if (inside(corners[i])) {
            ++num_inside;
            inside_sum += CornerPos(corners[i]);
          }
        }
        if (num_crossed == 2) {
          add_segment(crossed[0], crossed[1], n, inside_sum / num_inside);
        } else if (num_crossed == 4) {
          // Ambiguous face: cut off each inside corner (inside corners separated).
          for (int i = 0; i < 4; ++i)
            if (inside(corners[i]))
              add_segment(edges[(i + 3) % 4], edges[i], n, CornerPos(corners[i]));
        }
      }
    }

    // Chain the segments into polygons and triangulate each.
    bool used[12] = {};
    int count = 0;
    for (int start = 0; start < 12; ++start) {
      if (next[start] < 0 && prev[start] < 0) continue;
      if (next[start] < 0 || prev[start] < 0) Fail("open polygon", mc);
      if (used[start]) continue;
      std::vector<int> poly;
      for (int e = start; !used[e]; e = next[e]) {
        used[e] = true;
        poly.push_back(e);
      }
      if (poly.back() != prev[start]) Fail("broken cycle", mc);
      const int n = static_cast<int>(poly.size());
      constexpr double kInf = std::numeric_limits<double>::infinity();
      auto weight = [&](int i, int j) {
        if (j == i + 1 || (i == 0 && j == n - 1)) return 0.0;  // a polygon side
        if (share_face(poly[i], poly[j])) return kInf;
        return (mid[poly[i]] - mid[poly[j]]).squaredNorm();
      };
      // Minimum-weight triangulation of the sub-polygons i..j.
      std::vector<double> best(n * n, 0.0);
      std::vector<int> split(n * n, -1);
      for (int len = 2; len < n; ++len)
        for (int i = 0; i + len < n; ++i) {
          const int j = i + len;
          double b = kInf;
          for (int k = i + 1; k < j; ++k) {
            const double c = best[i * n + k] + best[k * n + j] + weight(i, k) + weight(k, j);
            if (c < b) {
              b = c;
              split[i * n + j] = k;
            }
          }
          best[i * n + j] = b;
        }
      if (!(best[n - 1] < kInf)) Fail("no valid triangulation", mc);
      std::vector<std::pair<int, int>> stack{{0, n - 1}};
      while (!stack.empty()) {
        const auto [i, j] = stack.back();
        stack.pop_back();
        if (j - i < 2) continue;
        const int k = split[i * n + j];
        if (count == McTables::kMaxTriangles) Fail("too many triangles", mc);
        t.triangles[mc][count++] = {static_cast<std::uint8_t>(poly[i]),
                                    static_cast<std::uint8_t>(poly[k]),
                                    static_cast<std::uint8_t>(poly[j])};
        stack.push_back({k, j});
        stack.push_back({i, k});
      }
    }
    t.num_triangles[mc] = static_cast<std::uint8_t>(count);
    if (count > t.max_triangles) t.max_triangles = count;
  }
  return t;
}

}  // namespace

const McTables& MarchingCubesTables() {
  static const McTables tables = Generate();
  return tables;
}

}  // namespace mpm
