#pragma once

/// @file
/// The tour viewer's page and scripts, built into the binary (client/viewer/embed_asset.cmake)
/// so that `taskseq solve --html` writes a self-contained page without reading any file.

#include <string_view>

namespace taskseq::client::viewer {

/// three.js, minified, from Debian's libjs-three (MIT licence).
std::string_view ThreeJs();

/// three.js's OrbitControls (examples/js/controls), from the same package.
std::string_view OrbitControlsJs();

/// The page: style, layout and the placeholders TourHtml fills.
std::string_view TourViewerHtml();

/// The viewer: reads the tour data from the page, builds the scene and plays it.
std::string_view TourViewerJs();

}  // namespace taskseq::client::viewer
