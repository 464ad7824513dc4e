// `rectatlas render MESH [--texture T.png] [--camera ...] [--size WxH] [--mip L] -o out.png`:
// a plain render for people to look at, headless on Vulkan (lavapipe on a machine without GPU);
// --pass layout (issue 6 item 5): with --layout gmcg|mcg, or for a mesh without UVs, the T-layout
// is computed in-process (core::computeLayout, as `rectatlas layout` does; paper §3) and its layout
// mesh drawn: each patch a colour, the fenced regions shaded as in the paper's Fig. 7 (§3.3, §3.6:
// regular green, valence < 4 orange, valence > 4 blue; a degenerate region, one singular vertex
// and no face, as a purple disk on the vertex where it is visible), fences dark in their tint, cuts (patch
// boundaries, the motorcycle graph) near-black; -v prints the regions and their pixel counts. For a
// mesh with UVs (such as bake's mesh.obj) and no --layout it colours the UV charts instead and
// draws the cuts between them (the layout is not recoverable from a triangulated atlas mesh).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/render/camera.h"
#include "rectatlas/render/context.h"
#include "rectatlas/render/display_mesh.h"
#include "rectatlas/render/image_diff.h"
#include "rectatlas/render/renderer.h"
#include "rectatlas/render/texture.h"
#include "rectatlas/render/vk_check.h"

namespace rectatlas::cli {

namespace {

struct RenderOptions {
  std::string input;
  std::string texture;
  std::string camera;  // "ex,ey,ez,tx,ty,tz,ux,uy,uz,fovy"
  std::string size = "512x512";
  float mip = -1.0f;
  bool trilinear = false;
  std::string pass = "textured";
  std::string layout;  // gmcg, mcg, or "" (layout pass: gmcg for meshes without UVs)
  double tmax = 20;    // T_max of the fenced regions (§3.6), as `rectatlas layout --tmax`
  std::string device;
  bool validation = false;
  std::string output;
  bool verbose = false;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<float> parseNumbers(const std::string& text, const char* what, size_t count) {
  std::vector<float> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw core::InvalidInput(std::string(what) + ": '" + item + "' is not a number");
    }
  }
  if (values.size() != count)
    throw core::InvalidInput(std::string(what) + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                             std::to_string(values.size()));
  return values;
}

void parseSize(const std::string& text, uint32_t* w, uint32_t* h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X') || a == 0 || b == 0 ||
      a > 8192 || b > 8192)
    throw core::InvalidInput("--size: '" + text + "' is not WxH with 1 <= W, H <= 8192");
  *w = a, *h = b;
}

// A UV checker: 16 x 16 squares over [0, 1]^2, two light tones and a thin darker grid.
render::HostImage uvChecker() {
  constexpr uint32_t kSize = 512, kCells = 16;
  render::HostImage image(kSize, kSize);
  for (uint32_t y = 0; y < kSize; ++y)
    for (uint32_t x = 0; x < kSize; ++x) {
      const uint32_t cx = x * kCells / kSize, cy = y * kCells / kSize;
      const bool odd = (cx + cy) % 2 == 1;
      glm::vec3 c = odd ? glm::vec3(0.85f, 0.55f, 0.25f) : glm::vec3(0.95f, 0.93f, 0.88f);
      c *= 0.75f + 0.25f * float(cy) / float(kCells - 1);  // v direction readable at a glance
      image.set(x, y, glm::vec4(c, 1.0f));
    }
  return image;
}

// A distinct, stable colour per patch id (hash), for the patch pass and meshes without UVs.
glm::vec3 patchColour(uint32_t id) {
  uint32_t h = id * 2654435761u;
  h ^= h >> 16, h *= 0x7feb352du, h ^= h >> 15;
  return glm::vec3(0.35f) + 0.6f * glm::vec3(float(h & 255), float((h >> 8) & 255), float((h >> 16) & 255)) / 255.0f;
}

// What the layout pass draws per display face (the display id is the face index).
enum class Shade : uint8_t { None, Regular, Low, High, Degenerate };  // Low / High: valence < 4 / > 4
constexpr const char* kShadeNames[5] = {"none", "regular", "irregular_valence_lt4", "irregular_valence_gt4",
                                        "degenerate"};

// Fig. 7's overlay colours (degenerate regions are not in Fig. 7: purple).
glm::vec3 shadeTint(Shade s) {
  switch (s) {
    case Shade::Regular: return {0.20f, 0.78f, 0.30f};
    case Shade::Low: return {1.00f, 0.55f, 0.10f};
    case Shade::High: return {0.20f, 0.40f, 1.00f};
    case Shade::Degenerate: return {0.72f, 0.25f, 0.85f};
    case Shade::None: break;
  }
  return glm::vec3(0.0f);
}

// The computed T-layout as a drawable soup: one face per layout face (the refined mesh's when §3.5
// refined it), its patch and its fenced-region shade.
struct LayoutView {
  core::PolygonSoup soup;
  std::vector<uint32_t> facePatch;
  std::vector<Shade> faceShade;
  std::vector<uint32_t> degenerateVertices;  // the vertex of each degenerate region
  uint32_t regions[5] = {0, 0, 0, 0, 0};  // by Shade
  uint32_t patches = 0;
};

LayoutView computeLayoutView(const core::PolygonSoup& input, const RenderOptions& o) {
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(input);
  core::LayoutOptions options;
  options.mode = o.layout == "mcg" ? core::LayoutMode::Mcg : core::LayoutMode::Gmcg;
  options.fencedRegions.tmax = o.tmax;
  const core::LayoutResult layout = core::computeLayout(mesh, options);
  const core::HalfedgeMesh& m = layout.layoutMesh.mesh();
  LayoutView v;
  v.patches = layout.patchCount();
  v.soup.positions = m.positions();
  std::vector<uint32_t> corners;
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    corners.clear();
    const core::HalfedgeId first = m.halfedge(core::FaceId(f));
    core::HalfedgeId h = first;
    do {
      corners.push_back(m.tail(h).idx);
      h = m.next(h);
    } while (h != first && corners.size() <= m.degree(core::FaceId(f)));
    v.soup.addFace(corners.begin(), corners.end());
    v.facePatch.push_back(layout.patches.facePatch[f]);
  }
  v.faceShade.assign(m.faceCount(), Shade::None);
  const core::layout::FencedRegions& R = layout.regions;  // empty in Mcg mode
  for (const core::layout::FencedRegion& r : R.regions) {
    if (r.kind == core::layout::RegionKind::Dissolved) continue;  // a fallback took it (layout.h)
    const Shade s = r.kind == core::layout::RegionKind::Degenerate ? Shade::Degenerate
                    : r.kind == core::layout::RegionKind::Regular  ? Shade::Regular
                    : r.valence < 4                                ? Shade::Low
                                                                   : Shade::High;
    ++v.regions[size_t(s)];
  }
  for (uint32_t f = 0; f < m.faceCount() && f < R.faceRegion.size(); ++f) {
    const uint32_t r = R.faceRegion[f];
    if (r >= R.regions.size()) continue;
    const core::layout::FencedRegion& reg = R.regions[r];
    if (reg.kind == core::layout::RegionKind::Dissolved || reg.kind == core::layout::RegionKind::Degenerate) continue;
    v.faceShade[f] = reg.kind == core::layout::RegionKind::Regular ? Shade::Regular
                     : reg.valence < 4                              ? Shade::Low
                                                                    : Shade::High;
  }
  // Degenerate regions have no face: drawn as a disk on their vertex.
  for (const core::layout::FencedRegion& r : R.regions)
    if (r.kind == core::layout::RegionKind::Degenerate && r.vertex < m.vertexCount())
      v.degenerateVertices.push_back(r.vertex);
  if (!layout.validate().empty())
    std::fprintf(stderr, "rectatlas: render: the layout of %s is invalid (%s); drawn as it is\n", o.input.c_str(),
                 layout.validate().c_str());
  return v;
}

int runRender(const RenderOptions& o) {
  using namespace render;
  uint32_t width = 0, height = 0;
  parseSize(o.size, &width, &height);
  if (o.pass != "textured" && o.pass != "analytic" && o.pass != "patch" && o.pass != "layout")
    throw core::InvalidInput("--pass: '" + o.pass + "' is not textured, analytic, patch or layout");
  std::vector<float> cameraNumbers;
  if (!o.camera.empty()) cameraNumbers = parseNumbers(o.camera, "--camera", 10);

  auto t0 = std::chrono::steady_clock::now();
  const core::PolygonSoup soup = core::readMesh(o.input);
  // layout: one colour per UV chart (faces joined across edges with equal UVs, bake::uvCharts),
  // the cuts between charts drawn dark.
  std::vector<uint32_t> facePatch;
  const bool computedLayout = o.pass == "layout" && (!o.layout.empty() || soup.cornerTexcoords.empty());
  if (!o.layout.empty() && o.pass != "layout") throw core::InvalidInput("--layout needs --pass layout");
  LayoutView view;
  if (computedLayout) {
    view = computeLayoutView(soup, o);
    facePatch.resize(view.soup.faceCount());
    for (uint32_t f = 0; f < view.soup.faceCount(); ++f) facePatch[f] = f;  // display id = layout face
  } else if (o.pass == "layout" && !soup.cornerTexcoords.empty()) {
    bake::AtlasDescription size;
    size.width = size.height = 4096;  // UVs compared to 1e-4 of a texel of this size
    const std::vector<uint32_t> charts = bake::uvCharts(bake::atlasFromSoup(soup, size));
    facePatch.assign(soup.faceCount(), 0);
    uint32_t t = 0;
    for (uint32_t f = 0; f < soup.faceCount(); ++f)
      if (soup.degree(f) >= 3) facePatch[f] = charts[t], t += soup.degree(f) - 2;
  }
  const DisplayMesh display = displayMeshFromSoup(computedLayout ? view.soup : soup, facePatch);
  if (display.indices.empty()) throw core::InvalidInput(o.input + ": no face with 3 or more corners to draw");
  HostImage textureImage = o.texture.empty() ? uvChecker() : readImageFile(o.texture);
  const double readSeconds = secondsSince(t0);

  Context ctx;
  ContextOptions contextOptions;
  contextOptions.validation = o.validation;
  contextOptions.deviceName = o.device;
  std::string message;
  const Status status = createContext(ctx, contextOptions, &message);
  if (status != Status::Ok) {
    std::fprintf(stderr, "rectatlas: render: %s\n", message.c_str());
    return kExitBadInput;
  }
  int exitCode = kExitOk;
  try {
    t0 = std::chrono::steady_clock::now();
    Renderer renderer = createRenderer(ctx);
    RenderTarget target = createRenderTarget(ctx, renderer, width, height);
    GpuMesh mesh = uploadMesh(ctx, display.vertices, display.indices);
    Image texture = createTexture(ctx, textureImage, VK_FORMAT_R8G8B8A8_UNORM, MipSource::DeviceBlit);
    const double setupSeconds = secondsSince(t0);

    Camera camera = frameBoundingBox(display.lo, display.hi);
    if (!cameraNumbers.empty()) {
      const auto& n = cameraNumbers;
      camera.eye = {n[0], n[1], n[2]};
      camera.target = {n[3], n[4], n[5]};
      camera.up = {n[6], n[7], n[8]};
      camera.fovyDegrees = n[9];
      if (!(n[9] > 0.0f && n[9] < 180.0f)) throw core::InvalidInput("--camera: fovy must be in (0, 180) degrees");
      if (glm::length(camera.target - camera.eye) == 0.0f) throw core::InvalidInput("--camera: eye equals target");
    }
    float nearPlane = 0, farPlane = 0;
    clipPlanesFor(camera, display.lo, display.hi, &nearPlane, &farPlane);
    DrawParams params;
    params.viewProjection = perspectiveViewProjection(camera, float(width) / float(height), nearPlane, farPlane);
    params.mipLevel = o.mip;
    params.trilinear = o.trilinear;
    const glm::vec3 extent = display.hi - display.lo;
    params.analyticK = glm::vec3(6.2831853f * 4.0f / std::max(1e-6f, std::max(extent.x, std::max(extent.y, extent.z))));
    const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);

    // Composite over a dark background; without UVs and without a texture, colour by face.
    const bool byPatch = o.pass == "patch" || o.pass == "layout" ||
                         (o.pass == "textured" && !display.hasUvs && o.texture.empty());
    const HostImage& source = o.pass == "analytic" ? frame.analytic : frame.textured;
    HostImage out(width, height);
    uint64_t shadedPixels[5] = {0, 0, 0, 0, 0}, cutPixels = 0;
    for (uint32_t y = 0; y < height; ++y)
      for (uint32_t x = 0; x < width; ++x) {
        const glm::vec4 patch = frame.patch.at(x, y);
        glm::vec3 c(0.18f);
        if (computedLayout && patch.w > 0.5f) {
          // Layout faces: the patch's colour under the region's tint; fences and cuts on top.
          const uint32_t f = uint32_t(patch.x);
          const Shade s = view.faceShade[f];
          // Patches in pastel tones, so that the saturated region overlays stand out (Fig. 7).
          c = glm::mix(patchColour(view.facePatch[f]), glm::vec3(0.9f), 0.6f);
          if (s != Shade::None) c = glm::mix(c, shadeTint(s), 0.8f);
          bool cut = false, fence = false;
          for (const glm::ivec2 d : {glm::ivec2(1, 0), glm::ivec2(-1, 0), glm::ivec2(0, 1), glm::ivec2(0, -1)}) {
            const int qx = int(x) + d.x, qy = int(y) + d.y;
            if (qx < 0 || qy < 0 || qx >= int(width) || qy >= int(height)) continue;
            const glm::vec4 q = frame.patch.at(uint32_t(qx), uint32_t(qy));
            if (q.w <= 0.5f) continue;
            const uint32_t g = uint32_t(q.x);
            cut = cut || view.facePatch[g] != view.facePatch[f];
            fence = fence || (view.faceShade[g] != s && s != Shade::None);
          }
          if (fence) c = shadeTint(s) * 0.45f;
          if (cut) c = glm::vec3(0.05f), ++cutPixels;
          ++shadedPixels[size_t(s)];
          out.set(x, y, glm::vec4(c, 1.0f));
          continue;
        }
        if (patch.w > 0.5f) c = byPatch ? patchColour(uint32_t(patch.x)) : glm::vec3(source.at(x, y));
        if (o.pass == "layout" && patch.w > 0.5f)
          for (const glm::ivec2 d : {glm::ivec2(1, 0), glm::ivec2(-1, 0), glm::ivec2(0, 1), glm::ivec2(0, -1)}) {
            const int qx = int(x) + d.x, qy = int(y) + d.y;
            if (qx < 0 || qy < 0 || qx >= int(width) || qy >= int(height)) continue;
            const glm::vec4 q = frame.patch.at(uint32_t(qx), uint32_t(qy));
            if (q.w > 0.5f && q.x != patch.x) c = glm::vec3(0.05f);  // a cut
          }
        out.set(x, y, glm::vec4(c, 1.0f));
      }
    // Degenerate regions: a disk of 3 pixels on the vertex where one of its faces is what the
    // camera sees there (so hidden ones stay hidden).
    uint32_t visibleDegenerate = 0;
    for (uint32_t vertex : view.degenerateVertices) {
      const core::Vec3d& p = view.soup.positions[vertex];
      const glm::vec4 clip = params.viewProjection * glm::vec4(float(p.x), float(p.y), float(p.z), 1.0f);
      if (clip.w <= 0.0f) continue;
      const float px = (clip.x / clip.w * 0.5f + 0.5f) * float(width), py = (clip.y / clip.w * 0.5f + 0.5f) * float(height);
      bool visible = false;
      for (int dy = -1; dy <= 1 && !visible; ++dy)
        for (int dx = -1; dx <= 1 && !visible; ++dx) {
          const int qx = int(std::floor(px)) + dx, qy = int(std::floor(py)) + dy;
          if (qx < 0 || qy < 0 || qx >= int(width) || qy >= int(height)) continue;
          const glm::vec4 q = frame.patch.at(uint32_t(qx), uint32_t(qy));
          if (q.w <= 0.5f) continue;
          const uint32_t f = uint32_t(q.x);
          for (uint32_t k = 0; k < view.soup.degree(f); ++k) visible = visible || view.soup.faceCorners(f)[k] == vertex;
        }
      if (!visible) continue;
      ++visibleDegenerate;
      for (int qy = int(py) - 4; qy <= int(py) + 4; ++qy)
        for (int qx = int(px) - 4; qx <= int(px) + 4; ++qx) {
          if (qx < 0 || qy < 0 || qx >= int(width) || qy >= int(height)) continue;
          const float d = std::hypot(float(qx) + 0.5f - px, float(qy) + 0.5f - py);
          if (d > 3.5f) continue;
          out.set(uint32_t(qx), uint32_t(qy), glm::vec4(d > 2.5f ? glm::vec3(0.08f) : shadeTint(Shade::Degenerate), 1.0f));
          shadedPixels[size_t(Shade::Degenerate)] += d <= 2.5f;
        }
    }
    writePng(o.output, out);
    if (o.verbose && computedLayout) {
      std::fprintf(stderr, "layout %s: %u patches, %u layout faces; fenced regions:", o.layout.empty() ? "gmcg" : o.layout.c_str(),
                   view.patches, view.soup.faceCount());
      for (size_t k = 1; k < 5; ++k) std::fprintf(stderr, " %s %u", kShadeNames[k], view.regions[k]);
      std::fprintf(stderr, "; pixels:");
      for (size_t k = 0; k < 5; ++k) std::fprintf(stderr, " %s %llu", kShadeNames[k], (unsigned long long)shadedPixels[k]);
      std::fprintf(stderr, " cut %llu; visible degenerate %u\n", (unsigned long long)cutPixels, visibleDegenerate);
    } else if (o.verbose && o.pass == "layout") {
      std::fprintf(stderr, "layout pass: UV charts of %s (no fenced regions; --layout gmcg computes the T-layout)\n",
                   o.input.c_str());
    }
    if (o.verbose)
      std::fprintf(stderr, "device %s; read %.3f s, setup %.3f s, frame %ux%u %.3f s\n", ctx.properties.deviceName,
                   readSeconds, setupSeconds, width, height, frame.seconds);
    destroyImage(ctx, texture);
    destroyMesh(ctx, mesh);
    destroyRenderTarget(ctx, target);
    destroyRenderer(ctx, renderer);
  } catch (const VulkanError& e) {
    std::fprintf(stderr, "rectatlas: render: %s\n", e.what());
    exitCode = kExitBadInput;
  } catch (...) {
    destroyContext(ctx);
    throw;
  }
  destroyContext(ctx);
  if (exitCode == kExitOk && o.validation && validationMessageCount(ctx) > 0) {
    std::fprintf(stderr, "rectatlas: render: %u Vulkan validation messages\n", validationMessageCount(ctx));
    exitCode = kExitCheckFailed;
  }
  return exitCode;
}

}  // namespace

Command addRenderCommand(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Render a mesh headless on Vulkan (Mesa lavapipe works without a GPU) to an 8-bit PNG:\n"
      "its texture looked up with its UVs (a UV checker without --texture; a colour per face when\n"
      "the mesh has no UVs either), or the analytic reference signal, or the patch ids, or the layout\n"
      "(--layout gmcg|mcg, default without UVs: the T-layout computed here, patches coloured, fenced\n"
      "regions shaded as the paper's Fig. 7 - regular green, valence < 4 orange, > 4 blue, degenerate\n"
      "purple - and cuts dark; a mesh with UVs and no --layout: its UV charts coloured, cuts dark). The default\n"
      "camera frames the bounding box. Polygons are triangulated by fan. Exit code 1 when no\n"
      "Vulkan device exists.");
  cmd->add_option("mesh", options->input, "mesh file (.obj with UVs, .ply, .gltf, .glb)")->required();
  cmd->add_option("-o,--output", options->output, "PNG to write")->required();
  cmd->add_option("--texture", options->texture, "texture image (PNG, EXR, ...); OBJ v = 0 is its bottom row");
  cmd->add_option("--camera", options->camera, "eye,target,up,fovy: 10 comma-separated numbers, fovy in degrees");
  cmd->add_option("--size", options->size, "viewport WxH in pixels (default 512x512)");
  cmd->add_option("--mip", options->mip, "MIP level pinned by textureLod; < 0 (default): free");
  cmd->add_flag("--trilinear", options->trilinear, "free level only: blend MIP levels");
  cmd->add_option("--pass", options->pass,
                  "textured (default), analytic, patch, or layout (T-layout with fenced regions, or UV charts)");
  cmd->add_option("--layout", options->layout,
                  "layout pass: compute the T-layout in-process (gmcg or mcg; default for meshes without UVs: "
                  "gmcg) and shade its fenced regions as the paper's Fig. 7")
      ->check(CLI::IsMember({"gmcg", "mcg"}));
  cmd->add_option("--tmax", options->tmax, "layout pass: T_max in multiples of the average face area (default 20)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--device", options->device, "Vulkan device name substring (default: the first)");
  cmd->add_flag("--validation", options->validation, "enable the Vulkan validation layer; messages fail (exit 2)");
  cmd->add_flag("-v,--verbose", options->verbose, "print the device and timings to stderr");
  return {cmd, [options] { return runRender(*options); }};
}

}  // namespace rectatlas::cli
