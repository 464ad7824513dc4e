// Tangent frames of the atlas (bake/), the ones the glTF export must write as TANGENT so that the
// engine decodes the normal map in the frame it was baked in (DESIGN.md "Triangulation is chosen
// once"). MikkTSpace-like, but simpler and fully specified here:
//
// 1. Per triangle, with image axes s = u (columns, right) and t = -v (rows up: OBJ / glTF normal
//    map "+Y is up"), solve dP = T ds + B dt for T and B from the two edges of corner 0. A triangle
//    whose UV area is below 1e-12 texel^2 contributes nothing.
// 2. A vertex is a distinct (position index, normal bits, uv bits) triple. Its T (and B) is the sum
//    over its corners of the triangle's normalized T (B) weighted by the corner's 3D angle.
// 3. Per vertex: tangent = normalize(T - N (N . T)) with N its normal (when that is zero: any unit
//    vector perpendicular to N, chosen from N alone), w = +1 when (N x tangent) . B >= 0, else -1.
// The shader's bitangent is w * cross(N, tangent) (glTF 2.0). At a texel the bake interpolates N
// and tangent.xyz with the texel's barycentrics, normalizes N, Gram-Schmidts the tangent against
// it and takes w of the triangle's corner 0.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/bake/texel_grid.h"

namespace rectatlas::bake {

// One tangent per corner (3 per triangle): xyz unit, perpendicular to the corner normal, w = +-1.
std::vector<glm::vec4> computeCornerTangents(const BakeAtlas& atlas);

}  // namespace rectatlas::bake
