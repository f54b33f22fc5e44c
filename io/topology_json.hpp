#pragma once
// The topology report as JSON text: what `malha inspect --json` prints, for any caller.
#include <string>

#include "malha/topology/mesh_report.hpp"

namespace malha::io {

/// One JSON object (two-space indented, no trailing newline) with every field of the report;
/// "genus" is null where it is undefined.
std::string format_topology_report(const TopologyReport& report);

}  // namespace malha::io
