// Texel G-buffer (issue 6, item 6): the mesh rasterized in UV space on the device, so that pixel
// (i, j) of a W x H target is atlas texel (i, j) and holds the surface point the texel centre maps
// to: position, normal, tangent and patch id. What bake/ can use in place of its CPU inverse map.
//
// Boundary texels: a patch's texel centres lie ON its rectangle's edges (DESIGN.md, "texels sit
// on the patch grid"), where triangle rasterization covers only one side of each edge (top-left
// rule) and no side of the chart's outer boundary. The corners are therefore also drawn as points
// and the edges as lines (polygonMode POINT / LINE, need fillModeNonSolid; lavapipe has it), in
// that order, then the triangles over them: a texel centre on an edge or corner keeps the point or
// line sample, every other covered texel the triangle's. (Line rasterization alone drops some
// segment end points: on lavapipe, one corner of a rectangle.)
// Lines and points rasterize every texel within half a texel of them; only a texel whose centre
// lies on the edge or corner (within 1e-3 texel) keeps their sample, so that a centre near but off
// an edge (outside a chart, or on another triangle's edge) takes no projected surface point.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/render/context.h"
#include "rectatlas/render/display_mesh.h"
#include "rectatlas/render/host_image.h"

namespace rectatlas::render {

// One corner of a triangle of the G-buffer pass (shaders/shared.h RA_TEXEL_LOCATION_*).
struct TexelVertex {
  glm::vec3 position;
  glm::vec3 normal;   // unit
  glm::vec4 tangent;  // xyz unit, along +u; w = +-1, bitangent = w * cross(normal, tangent)
  glm::vec2 uv;       // texture space as MeshVertex::uv (v = 0 at the first row)
  uint32_t patchId;
};
static_assert(sizeof(TexelVertex) == 52);

// Triangle list with the flat normal and tangent of each triangle (dP/du projected off the
// normal; the sign from the UV orientation). Triangles with zero area in 3D or in UV get a zero
// normal / tangent.
std::vector<TexelVertex> flatTexelVertices(const DisplayMesh& mesh);

struct TexelRasterizer {
  VkRenderPass renderPass = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
  VkPipeline fill = VK_NULL_HANDLE;
  VkPipeline lines = VK_NULL_HANDLE;   // null when the device lacks fillModeNonSolid
  VkPipeline points = VK_NULL_HANDLE;  // likewise
};
TexelRasterizer createTexelRasterizer(Context& context);
void destroyTexelRasterizer(Context& context, TexelRasterizer& rasterizer);

struct TexelGBuffer {
  HostImage position;  // (x, y, z, 1) where a surface point was found; (0, 0, 0, 0) elsewhere
  HostImage normal;    // (nx, ny, nz, patch id)
  HostImage tangent;   // (tx, ty, tz, sign)
  // (w0, w1, w2, t): barycentric coordinates of corners 3t, 3t + 1, 3t + 2 of the triangle list
  // (t is the triangle's index in it), where position.w = 1.
  HostImage barycentric;
  bool boundaryTexels = true;  // false: no point/line passes, texels on chart edges may be missing
  double seconds = 0;
};
// Rasterizes the triangle list into a width x height texel grid.
// \pre triangles.size() / 3 < 2^24 (the triangle index travels as a float).
TexelGBuffer rasterizeTexels(Context& context, const TexelRasterizer& rasterizer,
                             std::span<const TexelVertex> triangles, uint32_t width, uint32_t height);

}  // namespace rectatlas::render
