#pragma once

// Figures drawn with cairo into an SVG or PNG file, by the path's extension.

#include <cairo.h>

#include <filesystem>
#include <functional>

namespace gd::results {

// Draws `draw` on a width × height (points, = pixels for PNG) surface and
// writes it to `path` (.svg or .png). Throws ResultsError naming the path for
// another extension or a file cairo cannot write.
void WriteCairoFile(const std::filesystem::path& path, double width, double height,
                    const std::function<void(cairo_t*)>& draw);

}  // namespace gd::results
