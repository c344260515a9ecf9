// Small scenes that ask for big work (issue 17): each is a few hundred bytes of JSON (the
// mpm.v1.Scene mapping) that admission (scene/admission.h) must refuse before sampling.
// - kHugeBoxScene: one box 0.98 m wide at resolution 64 with 512 particles per cell (about
//   126 million particles): RESOURCE_EXHAUSTED at objects[0].sampling.
// - kEmbeddedCubeScene: an embedded 8-vertex OBJ cube (0.9 m) at resolution 1024 (6.3e9
//   lattice cells): RESOURCE_EXHAUSTED at objects[0].
// - kNffOutsideScene: an NFF octahedron of radius 5 m at the origin, outside the 1 m domain:
//   INVALID_ARGUMENT at objects[0].
// And two that admission accepts but that take seconds to build (sampled in the session):
// - kBigBoxScene: a box 0.41 m wide at resolution 256 (about 9.3 million particles);
// - kBigCubeMeshScene: the embedded cube (0.4 m) volume-filled at resolution 256 (about 8.4
//   million particles, each kept one through the winding number).
#pragma once

namespace mpm::test {

inline constexpr char kHugeBoxScene[] = R"({"name": "huge-box",
 "domain": {"resolution": 64},
 "objects": [{"name": "box", "material": "fluid",
   "box": {"size": {"x": 0.98, "y": 0.98, "z": 0.98}},
   "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}},
   "sampling": {"particlesPerCell": 512}}]})";

// "data" is base64 of an OBJ cube of edge 1 centred at the origin (8 v, 12 f).
inline constexpr char kEmbeddedCubeScene[] = R"({"name": "cube-1024",
 "domain": {"resolution": 1024},
 "objects": [{"name": "cube", "material": "elastic",
   "mesh": {"format": "obj", "data": "diAtMC41IC0wLjUgLTAuNQp2IDAuNSAtMC41IC0wLjUKdiAwLjUgMC41IC0wLjUKdiAtMC41IDAuNSAtMC41CnYgLTAuNSAtMC41IDAuNQp2IDAuNSAtMC41IDAuNQp2IDAuNSAwLjUgMC41CnYgLTAuNSAwLjUgMC41CmYgMSAzIDIKZiAxIDQgMwpmIDUgNiA3CmYgNSA3IDgKZiAxIDIgNgpmIDEgNiA1CmYgNCA3IDMKZiA0IDggNwpmIDEgNSA4CmYgMSA4IDQKZiAyIDMgNwpmIDIgNyA2Cg=="},
   "transform": {"scale": 0.9, "translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})";

// "data" is base64 of the NFF line "oct 0 0 0 5 5 5".
inline constexpr char kNffOutsideScene[] = R"({"name": "nff-outside",
 "objects": [{"name": "oct", "material": "fluid",
   "mesh": {"format": "nff", "data": "b2N0IDAgMCAwIDUgNSA1Cg=="}}]})";

inline constexpr char kBigBoxScene[] = R"({"name": "big-box",
 "domain": {"resolution": 256},
 "objects": [{"name": "box", "material": "fluid",
   "box": {"size": {"x": 0.41, "y": 0.41, "z": 0.41}},
   "transform": {"translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})";

inline constexpr char kBigCubeMeshScene[] = R"({"name": "big-cube-mesh",
 "domain": {"resolution": 256},
 "objects": [{"name": "cube", "material": "elastic",
   "mesh": {"format": "obj", "data": "diAtMC41IC0wLjUgLTAuNQp2IDAuNSAtMC41IC0wLjUKdiAwLjUgMC41IC0wLjUKdiAtMC41IDAuNSAtMC41CnYgLTAuNSAtMC41IDAuNQp2IDAuNSAtMC41IDAuNQp2IDAuNSAwLjUgMC41CnYgLTAuNSAwLjUgMC41CmYgMSAzIDIKZiAxIDQgMwpmIDUgNiA3CmYgNSA3IDgKZiAxIDIgNgpmIDEgNiA1CmYgNCA3IDMKZiA0IDggNwpmIDEgNSA4CmYgMSA4IDQKZiAyIDMgNwpmIDIgNyA2Cg=="},
   "transform": {"scale": 0.4, "translation": {"x": 0.5, "y": 0.5, "z": 0.5}}}]})";

}  // namespace mpm::test
