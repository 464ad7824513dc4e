// PolygonSoup::validate(): the contract every reader guarantees before it returns.
#include "rectatlas/core/polygon_soup.h"

#include <string>

#include "rectatlas/core/errors.h"

namespace rectatlas::core {

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw InvalidInput((source.empty() ? std::string("mesh") : source) + ": " + what);
}

void checkCornerIndices(const PolygonSoup& m, const std::vector<uint32_t>& cornerIndices,
                        size_t count, const char* kind) {
  if (cornerIndices.empty()) return;
  if (cornerIndices.size() != m.corners.size())
    fail(m.source, std::string(kind) + " indices: " + std::to_string(cornerIndices.size()) +
                       " for " + std::to_string(m.corners.size()) + " face corners");
  for (size_t c = 0; c < cornerIndices.size(); ++c)
    if (cornerIndices[c] >= count)
      fail(m.source, std::string(kind) + " index " + std::to_string(cornerIndices[c]) +
                         " out of range (" + std::to_string(count) + " " + kind + "s)");
}

}  // namespace

void PolygonSoup::validate() const {
  if (faceStart.empty() || faceStart.front() != 0 || faceStart.back() != corners.size())
    fail(source, "malformed face table");
  for (uint32_t v = 0; v < positions.size(); ++v)
    if (!isFinite(positions[v]))
      fail(source, "vertex " + std::to_string(v + 1) + " has a non-finite coordinate");
  for (uint32_t f = 0; f < faceCount(); ++f) {
    if (degree(f) < 3)
      fail(source, "face " + std::to_string(f + 1) + " has " + std::to_string(degree(f)) +
                       " vertices; a face needs at least 3");
    if (degree(f) > kMaxFaceDegree)
      fail(source, "face " + std::to_string(f + 1) + " has " + std::to_string(degree(f)) +
                       " vertices (more than the limit of " + std::to_string(kMaxFaceDegree) + ")");
    for (uint32_t c = faceStart[f]; c < faceStart[f + 1]; ++c)
      if (corners[c] >= positions.size())
        fail(source, "face " + std::to_string(f + 1) + " refers to vertex " +
                         std::to_string(corners[c] + 1) + " of " + std::to_string(positions.size()));
  }
  checkCornerIndices(*this, cornerTexcoords, texcoords.size(), "texcoord");
  checkCornerIndices(*this, cornerNormals, normals.size(), "normal");
  for (const Vec2d& t : texcoords)
    if (!std::isfinite(t.x) || !std::isfinite(t.y)) fail(source, "non-finite texture coordinate");
  if (!faceMaterials.empty()) {
    if (faceMaterials.size() != faceCount()) fail(source, "material table has the wrong length");
    for (uint32_t mtl : faceMaterials)
      if (mtl >= materialNames.size()) fail(source, "material index out of range");
  }
}

}  // namespace rectatlas::core
