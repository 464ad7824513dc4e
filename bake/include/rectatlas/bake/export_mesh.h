// The baked atlas as a mesh for a game engine (glTF export, issue 7): the triangulation the bake
// used, the normals it interpolated and TANGENT = its tangent frames (tangent_frames.h), so the
// engine decodes the normal map in the frame it was baked in (DESIGN.md "Triangulation is chosen
// once"). One vertex per distinct corner (position, normal, uv, tangent), first-come numbering,
// so the result is deterministic.
#pragma once

#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/gltf_export.h"

namespace rectatlas::bake {

// UVs in glTF convention: ((u + 0.5) / width, (v + 0.5) / height), v down the image, so a texel
// centre of the atlas is a texel centre of the exported texture.
// \pre atlas.validate() is empty.
core::ExportMesh exportMeshOf(const BakeAtlas& atlas);

}  // namespace rectatlas::bake
