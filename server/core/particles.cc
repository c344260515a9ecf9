#include "core/particles.h"

#include "core/cache_aligned.h"

namespace mpm {

void Particles::Add(const Vec3& position, const Vec3& velocity, Real particle_mass, Real volume,
                    std::uint16_t material_id, std::uint16_t object_id) {
  x.push_back(position);
  v.push_back(velocity);
  c.push_back(Mat3::Zero());
  f.push_back(Mat3::Identity());
  jp.push_back(1);
  j.push_back(1);
  mass.push_back(particle_mass);
  vol0.push_back(volume);
  material.push_back(material_id);
  object.push_back(object_id);
  id.push_back(static_cast<std::uint32_t>(id.size()));
}

namespace {
template <typename T>
void Gather(const std::vector<std::uint32_t>& order, std::vector<T>* a, std::vector<T>* scratch) {
  scratch->resize(a->size());
  const int n = static_cast<int>(order.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) (*scratch)[i] = (*a)[order[i]];
  a->swap(*scratch);
}
}  // namespace

std::size_t Particles::bytes() const {
  return CapacityBytes(x) + CapacityBytes(v) + CapacityBytes(c) + CapacityBytes(f) +
         CapacityBytes(jp) + CapacityBytes(j) + CapacityBytes(mass) + CapacityBytes(vol0) +
         CapacityBytes(material) + CapacityBytes(object) + CapacityBytes(id);
}

void Particles::Permute(const std::vector<std::uint32_t>& order, Particles* s) {
  Gather(order, &x, &s->x);
  Gather(order, &v, &s->v);
  Gather(order, &c, &s->c);
  Gather(order, &f, &s->f);
  Gather(order, &jp, &s->jp);
  Gather(order, &j, &s->j);
  Gather(order, &mass, &s->mass);
  Gather(order, &vol0, &s->vol0);
  Gather(order, &material, &s->material);
  Gather(order, &object, &s->object);
  Gather(order, &id, &s->id);
}

}  // namespace mpm
