// `rectatlas render MESH [--texture T.png] [--camera ...] [--size WxH] [--mip L] -o out.png`:
// a plain render for people to look at, headless on Vulkan (lavapipe on a machine without GPU);
// --pass layout colours the UV charts and draws the cuts between them (issue 6 item 5).
#include <chrono>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"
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
  if (o.pass == "layout" && !soup.cornerTexcoords.empty()) {
    bake::AtlasDescription size;
    size.width = size.height = 4096;  // UVs compared to 1e-4 of a texel of this size
    const std::vector<uint32_t> charts = bake::uvCharts(bake::atlasFromSoup(soup, size));
    facePatch.assign(soup.faceCount(), 0);
    uint32_t t = 0;
    for (uint32_t f = 0; f < soup.faceCount(); ++f)
      if (soup.degree(f) >= 3) facePatch[f] = charts[t], t += soup.degree(f) - 2;
  }
  const DisplayMesh display = displayMeshFromSoup(soup, facePatch);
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
    for (uint32_t y = 0; y < height; ++y)
      for (uint32_t x = 0; x < width; ++x) {
        const glm::vec4 patch = frame.patch.at(x, y);
        glm::vec3 c(0.18f);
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
    writePng(o.output, out);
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
      "(UV charts coloured, cuts between them dark). The default\n"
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
                  "textured (default), analytic, patch, or layout (UV charts coloured, cuts dark)");
  cmd->add_option("--device", options->device, "Vulkan device name substring (default: the first)");
  cmd->add_flag("--validation", options->validation, "enable the Vulkan validation layer; messages fail (exit 2)");
  cmd->add_flag("-v,--verbose", options->verbose, "print the device and timings to stderr");
  return {cmd, [options] { return runRender(*options); }};
}

}  // namespace rectatlas::cli
