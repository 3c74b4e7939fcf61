// The one-screen summary and the JSON report of a remesh run.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "isoremesh/metrics.h"
#include "isoremesh/remesh.h"

namespace isoremesh::cli {

struct RunSummary {
  std::string input_path;
  std::string output_path;
  const TriangleMesh& input;
  const RemeshResult& result;
  std::vector<StageTiming> timings;  //!< read, the library's stages, write, evaluate
  Topology input_topology;
  Topology output_topology;
  AngleStats angles;
  std::optional<DistanceStats> distance;
  bool ok = false;
};

void print_summary(const RunSummary& summary);
void write_json_report(const std::string& path, const RunSummary& summary);

}  // namespace isoremesh::cli
