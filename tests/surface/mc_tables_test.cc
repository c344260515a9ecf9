// The generated marching cubes table: each case is a surface over exactly its crossed edges,
// oriented outward, whose boundary on every cube face depends on that face's four signs only
// (so neighbouring cells always agree and meshes close).
#include "surface/mc_tables.h"

#include <map>
#include <set>
#include <utility>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace mpm {
namespace {

using Segment = std::pair<int, int>;  // directed, cube edge ids

struct Geometry {
  const McTables& t = MarchingCubesTables();
  Eigen::Vector3d Mid(int e) const {
    Eigen::Vector3d p(t.edge_origin[e][0], t.edge_origin[e][1], t.edge_origin[e][2]);
    p(t.edge_axis[e]) += 0.5;
    return p;
  }
  int Corner(int e, int end) const {
    const auto& o = t.edge_origin[e];
    return (o[0] | (o[1] << 1) | (o[2] << 2)) | (end << t.edge_axis[e]);
  }
  // Faces (axis * 2 + side) the edge lies on.
  std::set<int> Faces(int e) const {
    std::set<int> f;
    for (int a = 0; a < 3; ++a)
      if (a != t.edge_axis[e]) f.insert(a * 2 + t.edge_origin[e][a]);
    return f;
  }
  int CommonFace(int e0, int e1) const {
    for (int f : Faces(e0))
      if (Faces(e1).count(f)) return f;
    return -1;
  }
  bool Crossed(int mc, int e) const { return ((mc >> Corner(e, 0)) & 1) != ((mc >> Corner(e, 1)) & 1); }
  // Four-bit sign pattern of face f, corners in order of their index.
  int FacePattern(int mc, int f) const {
    int pattern = 0, bit = 0;
    for (int c = 0; c < 8; ++c)
      if (((c >> (f / 2)) & 1) == f % 2) pattern |= ((mc >> c) & 1) << bit++;
    return pattern;
  }
};

TEST(McTablesTest, TrianglesUseExactlyTheCrossedEdges) {
  Geometry g;
  EXPECT_LE(g.t.max_triangles, McTables::kMaxTriangles);
  EXPECT_EQ(g.t.num_triangles[0], 0);
  EXPECT_EQ(g.t.num_triangles[255], 0);
  for (int mc = 0; mc < 256; ++mc) {
    std::set<int> used;
    for (int i = 0; i < g.t.num_triangles[mc]; ++i)
      for (int e : g.t.triangles[mc][i]) {
        EXPECT_TRUE(g.Crossed(mc, e)) << "case " << mc;
        used.insert(e);
      }
    for (int e = 0; e < 12; ++e) EXPECT_EQ(used.count(e) == 1, g.Crossed(mc, e)) << "case " << mc;
  }
}

TEST(McTablesTest, TrianglesFaceTheOutside) {
  Geometry g;
  for (int mc = 0; mc < 256; ++mc)
    for (int i = 0; i < g.t.num_triangles[mc]; ++i) {
      const auto& tri = g.t.triangles[mc][i];
      const Eigen::Vector3d n = (g.Mid(tri[1]) - g.Mid(tri[0])).cross(g.Mid(tri[2]) - g.Mid(tri[0]));
      EXPECT_GT(n.norm(), 1e-9) << "case " << mc;
      // Sum over the triangle's edges of the direction from the inside end to the outside end.
      Eigen::Vector3d out = Eigen::Vector3d::Zero();
      for (int e : tri) out(g.t.edge_axis[e]) += ((mc >> g.Corner(e, 0)) & 1) ? 1 : -1;
      EXPECT_GT(n.dot(out), 0) << "case " << mc << " triangle " << i;
      // No triangle lies in a cube face.
      EXPECT_FALSE(g.CommonFace(tri[0], tri[1]) >= 0 && g.CommonFace(tri[0], tri[1]) == g.CommonFace(tri[1], tri[2]) &&
                   g.CommonFace(tri[1], tri[2]) == g.CommonFace(tri[0], tri[2]))
          << "case " << mc;
    }
}

TEST(McTablesTest, BoundaryOnEachFaceDependsOnlyOnThatFace) {
  Geometry g;
  // (face, pattern) -> directed boundary segments on that face.
  std::map<std::pair<int, int>, std::set<Segment>> seen;
  for (int mc = 0; mc < 256; ++mc) {
    std::map<Segment, int> directed;
    for (int i = 0; i < g.t.num_triangles[mc]; ++i)
      for (int k = 0; k < 3; ++k)
        ++directed[{g.t.triangles[mc][i][k], g.t.triangles[mc][i][(k + 1) % 3]}];
    std::map<int, std::set<Segment>> on_face;
    for (const auto& [seg, uses] : directed) {
      EXPECT_EQ(uses, 1) << "case " << mc;
      const bool interior = directed.count({seg.second, seg.first}) > 0;
      const int face = g.CommonFace(seg.first, seg.second);
      if (interior) {
        // Interior edges never join two vertices of one face (they would lie in it).
        EXPECT_LT(face, 0) << "case " << mc;
      } else {
        ASSERT_GE(face, 0) << "case " << mc << ": boundary edge off the cube faces";
        on_face[face].insert(seg);
      }
    }
    for (int f = 0; f < 6; ++f) {
      const auto key = std::make_pair(f, g.FacePattern(mc, f));
      auto [it, inserted] = seen.emplace(key, on_face[f]);
      if (!inserted) {
        EXPECT_EQ(it->second, on_face[f]) << "case " << mc << " face " << f;
      }
      // Ambiguous faces: every segment cuts off one inside corner.
      if (key.second == 0b1001 || key.second == 0b0110) {
        EXPECT_EQ(on_face[f].size(), 2u);
        for (const Segment& s : on_face[f]) {
          std::set<int> a{g.Corner(s.first, 0), g.Corner(s.first, 1)};
          int shared = -1;
          for (int c : {g.Corner(s.second, 0), g.Corner(s.second, 1)})
            if (a.count(c)) shared = c;
          ASSERT_GE(shared, 0);
          EXPECT_TRUE((mc >> shared) & 1) << "case " << mc << ": inside corners joined";
        }
      }
    }
  }
  // Opposite faces with the same pattern carry the same segments, reversed: the two cells
  // sharing a face traverse its segments in opposite directions.
  auto shift = [&](int e, int axis) {  // the parallel edge on the side-1 face
    for (int f = 0; f < 12; ++f)
      if (g.t.edge_axis[f] == g.t.edge_axis[e]) {
        auto o = g.t.edge_origin[e];
        o[axis] = 1;
        if (g.t.edge_origin[f] == o) return f;
      }
    return -1;
  };
  for (const auto& [key, segs] : seen) {
    const int f = key.first;
    if (f % 2 == 1) continue;
    const auto& other = seen.at({f + 1, key.second});
    std::set<Segment> mapped;
    for (const Segment& s : segs) mapped.insert({shift(s.second, f / 2), shift(s.first, f / 2)});
    EXPECT_EQ(mapped, other) << "face axis " << f / 2 << " pattern " << key.second;
  }
}

}  // namespace
}  // namespace mpm
