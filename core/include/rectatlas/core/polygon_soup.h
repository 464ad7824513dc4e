// The indexed polygon mesh exactly as a file gave it: what every reader returns and the OBJ writer
// takes. Faces of any degree in compressed rows (faceStart has one entry more than there are faces).
// Nothing is cleaned here: degenerate, duplicate and non-manifold faces are kept as read, so the
// mesh statistics see the file as it is and HalfedgeMesh::build decides what to split.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rectatlas/core/vec.h"

namespace rectatlas::core {

inline constexpr uint32_t kInvalidIndex = 0xffffffffu;

// Upper bound on the degree of one face. A real mesh's largest n-gon in the corpus has 24 sides;
// a bound keeps a hostile file from making one face of a million corners.
inline constexpr uint32_t kMaxFaceDegree = 65536;

struct PolygonSoup {
  std::string source;              // the file it came from, for messages
  std::vector<Vec3d> positions;    // one per vertex
  std::vector<uint32_t> faceStart; // face f has corners [faceStart[f], faceStart[f+1])
  std::vector<uint32_t> corners;   // position index of each corner

  // Optional attributes. Either empty, or one index per corner into the attribute array.
  std::vector<Vec2d> texcoords;
  std::vector<uint32_t> cornerTexcoords;
  std::vector<Vec3d> normals;
  std::vector<uint32_t> cornerNormals;

  // Optional material per face (index into materialNames), and the OBJ material library.
  std::vector<std::string> materialNames;
  std::vector<uint32_t> faceMaterials;
  std::string materialLibrary;

  PolygonSoup() { faceStart.push_back(0); }

  uint32_t faceCount() const { return static_cast<uint32_t>(faceStart.size() - 1); }
  uint32_t vertexCount() const { return static_cast<uint32_t>(positions.size()); }
  uint32_t degree(uint32_t f) const { return faceStart[f + 1] - faceStart[f]; }
  const uint32_t* faceCorners(uint32_t f) const { return corners.data() + faceStart[f]; }

  // Appends a face given by position indices (no attributes).
  void addFace(std::initializer_list<uint32_t> vs) {
    corners.insert(corners.end(), vs);
    faceStart.push_back(static_cast<uint32_t>(corners.size()));
  }
  template <typename It>
  void addFace(It begin, It end) {
    corners.insert(corners.end(), begin, end);
    faceStart.push_back(static_cast<uint32_t>(corners.size()));
  }

  // Throws InvalidInput naming the first problem: an index out of range, a non-finite
  // coordinate, a face with fewer than 3 or more than kMaxFaceDegree corners (repeated vertices
  // are allowed: the statistics count such faces as degenerate), attribute arrays of the wrong
  // length. Readers call it before returning.
  void validate() const;
};

}  // namespace rectatlas::core
