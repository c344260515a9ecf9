#include "core/material.h"

#include <cmath>

namespace mpm {

const char* MaterialTypeName(MaterialType type) {
  switch (type) {
    case MaterialType::kFluid: return "fluid";
    case MaterialType::kElastic: return "elastic";
    case MaterialType::kSnow: return "snow";
    case MaterialType::kSand: return "sand";
    case MaterialType::kPlasticine: return "plasticine";
    case MaterialType::kNeoHookean: return "neo_hookean";
  }
  return "unknown";
}

Real Material::SandAlpha() const {
  const double s = std::sin(double(friction_angle_deg) * M_PI / 180);
  return Real(std::sqrt(2.0 / 3.0) * 2 * s / (3 - s));
}

Real Material::SandTipStrain() const {
  if (cohesion <= 0) return 0;
  const double phi = double(friction_angle_deg) * M_PI / 180;
  const double bulk = double(Lambda()) + 2.0 * double(Mu()) / 3;
  return Real(double(cohesion) / std::tan(phi) / (3 * bulk));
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

namespace mpm {

std::vector<Material> BuiltinMaterials() {
  std::vector<Material> out{SeedFluid(), SeedElastic(), SeedSnow()};
  for (MaterialType t : {MaterialType::kSand, MaterialType::kPlasticine, MaterialType::kNeoHookean}) {
    Material m;
    m.name = MaterialTypeName(t);
    m.type = t;
    out.push_back(m);
  }
  return out;
}

}  // namespace mpm
