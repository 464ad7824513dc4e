// Baked images to files through OpenImageIO (bake/): 8- or 16-bit PNG (the format chosen by the
// file's extension must be PNG for integer formats), 32-bit float EXR on request. Integer codes are
// round(clamp(value, 0, 1) x max) and then the x2 midpoint relation and the pad relation are
// re-applied on the codes (enforceMidpointCodes, enforcePadCodes, enforceNodeCodes), so the stored
// texels themselves satisfy the seam relations at every MIP level 0..l; at nodes of five quarter
// turns the corner squares are re-fitted on the codes (enforceFiveTurnCodes, five_turn_nodes.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rectatlas/bake/bake_image.h"

namespace rectatlas::bake {

enum class PixelFormat : uint8_t { kUint8, kUint16, kFloat32 };

// Integer codes (max 255 or 65535) of every channel, row-major; relations may be null.
std::vector<uint16_t> quantize(const Image& image, uint32_t maxCode, const TexelSamples* relations);

// Writes path (.png for kUint8 / kUint16, .exr for kFloat32).
// \throw core::IoError naming the file and OpenImageIO's message.
void writeImage(const Image& image, const std::string& path, PixelFormat format,
                const TexelSamples* relations = nullptr);

// Reads any image OpenImageIO knows as float values in [0, 1] (tests).
// \throw core::IoError naming the file.
Image readImage(const std::string& path);

}  // namespace rectatlas::bake
