#include "session/checkpoint.h"

#include "session/blob.h"

namespace mpm {
namespace {
constexpr std::string_view kMagic = "MPMSTATE";
constexpr std::uint32_t kVersion = 1;
}  // namespace

std::string EncodeCheckpoint(const State& state) {
  BlobWriter w(kMagic, kVersion);
  w.Put<std::uint32_t>(sizeof(Real));
  w.Put(state.time);
  w.Put(state.frame);
  w.Put(state.substep);
  const Particles& p = state.particles;
  w.PutArray(p.x);
  w.PutArray(p.v);
  w.PutArray(p.c);
  w.PutArray(p.f);
  w.PutArray(p.jp);
  w.PutArray(p.j);
  w.PutArray(p.mass);
  w.PutArray(p.vol0);
  w.PutArray(p.material);
  w.PutArray(p.object);
  w.PutArray(p.id);
  return w.Finish();
}

Status DecodeCheckpoint(std::string bytes, const std::string& name, State* state) {
  BlobReader r;
  if (Status s = r.Open(std::move(bytes), kMagic, kVersion, name); !s.ok()) return s;
  std::uint32_t real_size = 0;
  if (!r.Get(&real_size) || real_size != sizeof(Real))
    return {StatusCode::kDataLoss, name + ": written by a build of another precision"};
  Particles& p = state->particles;
  const bool ok = r.Get(&state->time) && r.Get(&state->frame) && r.Get(&state->substep) &&
                  r.GetArray(&p.x) && r.GetArray(&p.v) && r.GetArray(&p.c) && r.GetArray(&p.f) &&
                  r.GetArray(&p.jp) && r.GetArray(&p.j) && r.GetArray(&p.mass) &&
                  r.GetArray(&p.vol0) && r.GetArray(&p.material) && r.GetArray(&p.object) &&
                  r.GetArray(&p.id);
  const std::size_t n = p.x.size();
  const bool sizes = p.v.size() == n && p.c.size() == n && p.f.size() == n && p.jp.size() == n &&
                     p.j.size() == n && p.mass.size() == n && p.vol0.size() == n &&
                     p.material.size() == n && p.object.size() == n && p.id.size() == n;
  return r.Done(ok && sizes);
}

}  // namespace mpm
