#pragma once

/// @file
/// GTSP-LIB files, in the format GLKH reads: TSPLIB headers (with or without a colon),
/// NODE_COORD_SECTION with EUC_2D, CEIL_2D, ATT or GEO distances, or EDGE_WEIGHT_SECTION
/// with EXPLICIT FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW or LOWER_DIAG_ROW;
/// GTSP_SET_SECTION lists each set as "id v1 v2 ... -1" with 1-based vertices.
/// Tour files: TOUR_SECTION with 1-based vertices, ended by -1.

#include <iosfwd>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

#include "core/gtsp/instance.h"

namespace taskseq::gtsp {

/// A parsed GTSP-LIB problem.
struct GtsplibProblem {
  std::string name;
  std::string comment;
  GtspInstance instance;
};

/// Parses a GTSP-LIB problem. Errors are InvalidArgument "SOURCE:LINE: reason".
absl::StatusOr<GtsplibProblem> ReadGtsplib(std::istream& in, const std::string& source = "input");

/// Reads the file at `path` (NotFound if it cannot be opened).
absl::StatusOr<GtsplibProblem> ReadGtsplibFile(const std::string& path);

/// Writes `instance` as EXPLICIT FULL_MATRIX. Integral costs are written as integers,
/// others with 17 significant digits; missing edges as "inf", which ReadGtsplib accepts
/// (GLKH does not).
void WriteGtsplib(const GtspInstance& instance, const std::string& name, std::ostream& out);

/// Parses a tour file; returns 0-based vertex ids. Errors name the line.
absl::StatusOr<std::vector<int>> ReadGtspTour(std::istream& in,
                                              const std::string& source = "input");

/// Reads the tour file at `path`.
absl::StatusOr<std::vector<int>> ReadGtspTourFile(const std::string& path);

/// Writes a tour file (1-based vertices) with its cost in the comment.
void WriteGtspTour(const std::string& name, const std::vector<int>& vertices, double cost,
                   std::ostream& out);

}  // namespace taskseq::gtsp
