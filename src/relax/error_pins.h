// Error pins (an addition to the paper's relaxation). Uniform Lloyd relaxation places vertices
// by area only. Where R is thinner or sharper than the output edge length (the tips of thin
// blades such as ears), the flattened 1-ring sees the vertices across the blade as near
// neighbours, the cells are pushed away from the rim, and relaxation steadily drifts the
// vertices off the tip: the relaxed mesh cuts the tip off and the input lies far from the
// result. Between Lloyd iterations, the vertices of R farthest from the current evolving mesh
// get a nearby free vertex moved exactly onto them; that vertex is then tethered to its pin (it
// may move only a little, to let the triangles around it relax) while the others relax around it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/evolving_mesh.h"
#include "mesh/reference_mesh.h"
#include "relax/worker_pool.h"

namespace isoremesh::relaxation {

struct PinStats {
  std::size_t candidates = 0;  //!< vertices of R farther than the limit from the mesh
  std::size_t pinned = 0;      //!< vertices moved onto one of them and tethered
};

//! One pass. A vertex of R off its boundary and feature lines is a candidate if no triangle of
//! the evolving mesh lies within `ratio` times that triangle's mean edge length of it (tested on
//! the nearest triangle, and first on the one that covered the previous vertex of R and its
//! three neighbours); h is then the nearest triangle's mean edge length. In order of decreasing
//! distance (ties by index), a candidate p farther than h from the pins of this pass gets the
//! nearest of the (at most 6) nearest free, untethered vertices among the nearest triangle's
//! vertices and their neighbours whose fan at p would neither fold against R's normals nor have
//! an angle below `min_angle_deg`. That vertex's surface point becomes p's, and it is tethered:
//! tether[v] = p, tether_r2[v] = (tether_length·h)² (tether_r2 < 0 marks untethered vertices;
//! both arrays have one entry per mesh vertex). Positions are updated; connectivity is not.
//! Deterministic for any thread count: the distances are computed in fixed chunks from the mesh
//! alone, the rest is serial.
PinStats pin_far_points(EvolvingMesh& mesh, const ReferenceMesh& reference,
                        const std::vector<std::uint8_t>& free, std::vector<Vec3>& tether,
                        std::vector<double>& tether_r2, double ratio, double tether_length,
                        double min_angle_deg, WorkerPool& pool);

}  // namespace isoremesh::relaxation
