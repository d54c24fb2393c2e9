// Shaded images of traced hits: grey level |n . view direction| per pixel (n the geometric normal
// of the hit face), misses a dark background.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "format/kdt_file.h"
#include "tracer/core/ray.h"

namespace kdt::tracer {

// RGB8 pixels, row-major from the top-left, for WIDTH x HEIGHT rays and their hits.
std::vector<uint8_t> shade_hits(const format::TreeView& tree, std::span<const Ray> rays,
                                std::span<const Hit> hits);

// Writes RGB8 PIXELS as a PNG (temporary file + rename). Throws std::runtime_error naming PATH.
void write_png(const std::string& path, uint32_t width, uint32_t height, std::span<const uint8_t> rgb);

}  // namespace kdt::tracer
