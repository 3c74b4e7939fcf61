// Straightest-path tracing on the reference mesh R (ALGORITHM.md §10.2, after geometry-central's
// traceGeodesic and Polthier & Schmies' straightest geodesics): walk a tangent vector across R's
// triangles, unfolding each neighbour into the current plane, stopping at feature and boundary
// edges (barriers).
#pragma once

#include "isoremesh/mesh.h"
#include "mesh/reference_mesh.h"

namespace isoremesh::relaxation {

struct TraceOptions {
  int max_steps = 1000;  //!< edge crossings and vertex passages before giving up
  //! After stopping at a barrier edge or vertex, the end point is moved this far (in
  //! barycentric units) towards the face's centroid, so it lies strictly inside the face.
  double barrier_step_back = 1e-9;
  //! A point with a barycentric coordinate >= 1 − vertex_snap is treated as the vertex itself.
  double vertex_snap = 1e-13;
};

enum class TraceStop {
  completed,   //!< the whole length was traced
  barrier,     //!< stopped at a feature or boundary edge/vertex of R (end stepped back inside)
  step_limit,  //!< max_steps reached; end is where the walk was
  degenerate,  //!< a zero-area face or invalid input; end is where the walk was
};

struct TraceResult {
  SurfacePoint end;
  TraceStop stop = TraceStop::completed;
  int steps = 0;               //!< edges crossed plus vertices passed
  double traced_length = 0.0;  //!< length actually walked
  //! Unit direction of the path at its end, in the end face's plane (reversing it retraces the
  //! path unless a vertex was passed).
  Vec3 end_direction;
};

//! Traces the straightest path from `start` for `length`, leaving in the direction of the 3D
//! vector `direction` projected into the start face's plane. When the start is a vertex of R
//! the direction is measured in the start face's plane and the angle outside that face is
//! rescaled to the vertex's total angle (the 2π-normalised tangent space of §10.2). A zero
//! length or a direction normal to the start face returns the start unchanged. Thread-safe
//! (reads R only); deterministic.
TraceResult trace_straightest(const ReferenceMesh& reference, const SurfacePoint& start,
                              const Vec3& direction, double length, const TraceOptions& options = {});

}  // namespace isoremesh::relaxation
