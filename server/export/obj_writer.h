// A surface mesh as Wavefront OBJ text, written by us (EncodeMesh's kObj; no assimp, no
// iostreams): one pass of std::to_chars into one pre-sized std::string.
//
// The file, line by line (ASCII, every line ends in "\n"; the layout of the Python client's
// encode_obj, client/python/mpm_client/export.py):
//   # mpm-service mesh: <V> vertices, <T> triangles
//   v <x> <y> <z>                     V lines: the vertices some triangle uses, in mesh order
//   vn <x> <y> <z>                    V lines: their normals, in the same order
//   g <object>
//   usemtl <material>
//   f <a>//<a> <b>//<b> <c>//<c>      T lines: the triangles in mesh order, corners in theirs
// - Numbers are single spaces apart. A float is the shortest decimal text that strtof and
//   from_chars read back as the same float (at most 9 significant digits, std::to_chars): in
//   fixed notation when 1e-6 <= |x| < 1e7 or x is 0 ("0.5", "-0.57735026", "0.00001", "-0",
//   "1234567.2"), otherwise the shorter of fixed and exponent, as std::to_chars chooses
//   ("3e-07", "1.1754944e-38", "1e+07", "123456792"). The fixed range is for readers that,
//   as assimp's does, read up to 15 digits after the point exactly but apply an exponent in
//   float: they get back every float with 1e-6 <= |x| < 1 (all 975k of surface_bench's export
//   ball, bitwise; with exponents 1,510 normal corners were 1 ulp off). assimp may still be
//   1 ulp off for |x| >= 1 (it adds the integer and the fraction in float); exact readers
//   (Blender's fast_float, strtof, Python's float) get every float back.
//   Indices are decimal, 1-based into the v (and the same vn) lines.
// - Vertices no triangle uses are left out and the others numbered in the mesh's order, so
//   that every reader (Blender keeps loose vertices, assimp drops them) sees the same mesh and,
//   when every vertex is used, v line i is vertex i - 1 of the mesh (and of its PLY and GLB).
//   Equal positions or normals are not merged.
// - No .mtl file and no `mtllib` line: readers (Blender, assimp) create a plain material named
//   by `usemtl`.
// - A mesh without triangles: "# mpm-service: object without a surface in this frame", then the
//   `g` and `usemtl` lines; no v, vn or f.
// No clock, version or locale enters: the same mesh and names give the same bytes everywhere.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace mpm {

// Replaces *bytes with the OBJ file of the triangles over `vertices`, with `normals[v]` the
// normal of vertex v. The caller has checked the mesh (CheckSurfaceMesh: finite vertices,
// indices below the vertex count), gives one normal per vertex that a triangle uses, and names
// without whitespace or control characters (each must stay one token of its line).
// std::bad_alloc when out of memory.
void WriteObj(std::span<const Eigen::Vector3f> vertices, std::span<const Eigen::Vector3f> normals,
              std::span<const std::array<std::uint32_t, 3>> triangles, std::string_view object,
              std::string_view material, std::string* bytes);

}  // namespace mpm
