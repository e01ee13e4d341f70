#include "results/cairo_file.h"

#include <cairo-svg.h>
#include <fmt/format.h>

#include "results/error.h"

namespace gd::results {

void WriteCairoFile(const std::filesystem::path& path, double width, double height,
                    const std::function<void(cairo_t*)>& draw) {
  const std::string ext = path.extension().string();
  if (ext != ".svg" && ext != ".png")
    throw ResultsError(fmt::format("{}: a figure is written as .svg or .png", path.string()));
  cairo_surface_t* surface =
      ext == ".svg" ? cairo_svg_surface_create(path.c_str(), width, height)
                    : cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(width),
                                                 static_cast<int>(height));
  cairo_t* cr = cairo_create(surface);
  draw(cr);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  cairo_status_t status = cairo_surface_status(surface);
  if (status == CAIRO_STATUS_SUCCESS && ext == ".png")
    status = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_finish(surface);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw ResultsError(
        fmt::format("{}: cannot be written: {}", path.string(), cairo_status_to_string(status)));
}

}  // namespace gd::results
