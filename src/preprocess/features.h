// Feature edges and the feature skeleton (paper §3.1; ALGORITHM.md §2): edges whose face
// normals differ by at least a threshold angle, user-tagged edges and boundary edges, chained
// into open backbones (between corners) and closed backbones (loops without corners).
#pragma once

#include <array>
#include <string_view>
#include <vector>

#include "mesh/reference_mesh.h"

namespace isoremesh {

struct FeatureOptions {
  double angle_deg = -1.0;  //!< tag edges whose face normals differ by >= this angle; < 0: off
  //! Hysteresis: a crease line that ends in the open is continued through edges whose normals
  //! differ by at least extension_ratio * angle_deg and that turn by at most 45 degrees from the
  //! line, so that a crease softening below the threshold is not cut short. 0: off.
  double extension_ratio = 0.5;
  //! User-tagged edges as pairs of (reference) vertex indices; each must be an edge of R.
  std::vector<std::array<Index, 2>> user_edges;
  //! A vertex on a feature line whose two feature edges turn by more than this becomes a
  //! corner; < 0: off (corners are then the vertices with feature valence != 2).
  double corner_angle_deg = -1.0;
  //! With corner_angle_deg: a turn becomes a corner only if the surface angle at the vertex on
  //! each side of the line is at least this (degrees); 0: every such turn does.
  double corner_min_sector_deg = 0.0;
  //! Backbones shorter than this fraction of the bounding-box diagonal are dropped (their edges
  //! untagged; boundary edges always stay): noise on scanned surfaces makes many tiny creases.
  //! 0: keep all.
  double min_backbone_length = 0.0;
};

//! Sets R.feature for crease and user edges (boundary edges are features already).
//! \throw InvalidInput naming the pair if a user edge is not an edge of R.
void tag_feature_edges(ReferenceMesh& reference, const FeatureOptions& options,
                       std::string_view name = "input");

//! Chains R's feature edges into backbones and finds the corners; linear in the feature edges.
//! With min_sector_deg > 0, a turn above corner_angle_deg makes a corner only where the surface
//! angle at the vertex on each side of the line is at least min_sector_deg (a corner in a
//! narrower wedge leaves a triangle with an angle below it).
FeatureSkeleton build_skeleton(const ReferenceMesh& reference, double corner_angle_deg = -1.0,
                               double min_sector_deg = 0.0);

//! Untags the crease edges of backbones shorter than min_length (absolute) that contain no
//! boundary edge; returns how many backbones were dropped. Rebuild the skeleton afterwards.
std::size_t drop_short_backbones(ReferenceMesh& reference, const FeatureSkeleton& skeleton,
                                 double min_length);

}  // namespace isoremesh
