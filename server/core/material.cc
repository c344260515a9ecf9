#include "core/material.h"

namespace mpm {

const char* MaterialTypeName(MaterialType type) {
  switch (type) {
    case MaterialType::kFluid: return "fluid";
    case MaterialType::kElastic: return "elastic";
    case MaterialType::kSnow: return "snow";
  }
  return "unknown";
}

Material SeedFluid() {
  Material m;
  m.name = "fluid";
  m.type = MaterialType::kFluid;
  return m;
}

Material SeedElastic() {
  Material m;
  m.name = "elastic";
  m.type = MaterialType::kElastic;
  return m;
}

Material SeedSnow() {
  Material m;
  m.name = "snow";
  m.type = MaterialType::kSnow;
  return m;
}

}  // namespace mpm
