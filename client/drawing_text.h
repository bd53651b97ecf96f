#pragma once

/// @file
/// What the plot (svg_plot) and the tour page (tour_html) both need from a result message:
/// its joint vectors as Eigen vectors, and text made safe inside their markup.

#include <string>

#include <Eigen/Core>
#include "absl/strings/str_replace.h"
#include "absl/strings/string_view.h"
#include "taskseq/v1/planner.pb.h"

namespace taskseq::client {

/// The values of `v` as a vector (of whatever size it has).
inline Eigen::VectorXd ToVector(const v1::JointVector& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.values().data(), v.values_size());
}

/// `text` as SVG or HTML text or attribute: a job's name or a task id may hold markup.
inline std::string XmlEscaped(absl::string_view text) {
  return absl::StrReplaceAll(text, {{"&", "&amp;"}, {"<", "&lt;"}, {">", "&gt;"}, {"'", "&apos;"}});
}

}  // namespace taskseq::client
