// Image files through OpenImageIO (image_io.h).
#include "rectatlas/bake/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "rectatlas/bake/five_turn_nodes.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::bake {

std::vector<uint16_t> quantize(const Image& image, uint32_t maxCode, const TexelSamples* relations) {
  std::vector<uint16_t> codes(image.pixels.size());
  for (size_t k = 0; k < codes.size(); ++k) {
    const float v = std::isfinite(image.pixels[k]) ? std::clamp(image.pixels[k], 0.0f, 1.0f) : 0.0f;
    codes[k] = static_cast<uint16_t>(std::lround(double(v) * maxCode));
  }
  if (relations) {
    enforceMidpointCodes(*relations, image.channels, codes);
    enforcePadCodes(*relations, image, maxCode, codes);
    enforceNodeCodes(*relations, image, maxCode, codes);
    enforceFiveTurnCodes(*relations, image, maxCode, codes);
  }
  return codes;
}

void writeImage(const Image& image, const std::string& path, PixelFormat format,
                const TexelSamples* relations) {
  const auto fail = [&](const std::string& why) { throw core::IoError(path + ": cannot write image: " + why); };
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
  if (!out) fail(OIIO::geterror());
  const OIIO::TypeDesc type = format == PixelFormat::kUint8    ? OIIO::TypeDesc::UINT8
                              : format == PixelFormat::kUint16 ? OIIO::TypeDesc::UINT16
                                                               : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(int(image.width), int(image.height), int(image.channels), type);
  if (!out->open(path, spec)) fail(out->geterror());
  bool ok = false;
  if (format == PixelFormat::kFloat32) {
    ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else {
    const std::vector<uint16_t> codes = quantize(image, format == PixelFormat::kUint8 ? 255 : 65535, relations);
    if (format == PixelFormat::kUint8) {
      std::vector<uint8_t> bytes(codes.begin(), codes.end());
      ok = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    } else {
      ok = out->write_image(OIIO::TypeDesc::UINT16, codes.data());
    }
  }
  if (!ok) fail(out->geterror());
  if (!out->close()) fail(out->geterror());
}

Image readImage(const std::string& path) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) throw core::IoError(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image image(uint32_t(spec.width), uint32_t(spec.height), uint32_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw core::IoError(path + ": cannot read image: " + in->geterror());
  in->close();
  return image;
}

}  // namespace rectatlas::bake
