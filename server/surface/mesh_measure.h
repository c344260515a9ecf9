// Measures of a SurfaceMesh for tests, benchmarks and tools: area, enclosed volume and the
// number of connected components. Units: the mesh's (m, m^2, m^3).
#pragma once

#include <cstddef>

#include "surface/surface_mesh.h"

namespace mpm {

struct MeshMeasure {
  double area = 0;            // sum of triangle areas
  double volume = 0;          // signed enclosed volume (divergence theorem; > 0 when outward)
  std::size_t components = 0;  // connected components of triangles sharing a vertex
};

MeshMeasure Measure(const SurfaceMesh& mesh);

}  // namespace mpm
