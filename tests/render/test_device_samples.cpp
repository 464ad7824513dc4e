// Device texel sample points (render/device_texel_samples.h, issue 6 item 6) against bake/'s CPU
// inverse map (computeTexelSamples) on every public corpus mesh: the same texels covered, the same
// roles, and surface positions within 1e-4 of the bounding-box diagonal, unit normals within 1e-2
// (but at ties: a texel centre on a crease edge, or in a sliver of no 3D area, where either triangle is right).
// Atlases: the computed GMCG atlas (as `rectatlas bake` makes it, default budget 2^20 texels) of every corpus mesh
// up to 10k faces, and on every mesh, large ones included, the face atlas (`bake --face-atlas 4`,
// 2 texels a side over 40k faces), whose layout costs nothing. The computed atlases of the meshes over 10k faces (T-layout and
// sizing take 10 s to minutes there) are left to tests/bench/bench_texel_samples.
// Plus a known answer on a hand-made two-patch atlas, a must-fail case (half-texel shifted UVs), and
// `rectatlas bake --texel-samples device` end to end against the CPU default.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sys/wait.h>

#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/render/device_texel_samples.h"
#include "bake/bake_test_util.h"
#include "render_test_util.h"
#include "../scratch_dir.h"

namespace rectatlas::render::test {
namespace {

namespace fs = std::filesystem;

struct Agreement {
  uint32_t cpuCovered = 0, deviceCovered = 0;
  uint32_t onlyCpu = 0, onlyDevice = 0, roleMismatch = 0;
  double maxPosition = 0, maxNormal = 0;  // |device - cpu|; position in units of the diagonal
  uint64_t compared = 0;
  // Texels the two paths took from two different triangles where either is right and the normals
  // may differ: the centre on a crease edge the two share (their corner normals differ at its
  // ends), or a triangle without 3D area that the map gives UV area (fg_testpilot's unwelded
  // input: the same surface point, a normal of no meaning). Positions are still checked there.
  uint64_t ties = 0;
  double maxTieNormal = 0;
};

bool degenerateIn3d(const bake::BakeAtlas& atlas, uint32_t t, double diagonal) {
  const auto& [a, b, c] = atlas.triangles[t];
  const glm::dvec3 pa(atlas.positions[a]), pb(atlas.positions[b]), pc(atlas.positions[c]);
  return glm::length(glm::cross(pb - pa, pc - pa)) <= 1e-12 * diagonal * diagonal;
}

// Triangles s and t share an edge whose corner normals differ (by more than 1e-3) at either end.
bool shareACrease(const bake::BakeAtlas& atlas, uint32_t s, uint32_t t) {
  int common = 0;
  bool differ = false;
  for (uint32_t i = 0; i < 3; ++i)
    for (uint32_t j = 0; j < 3; ++j)
      if (atlas.triangles[s][i] == atlas.triangles[t][j]) {
        ++common;
        differ |= glm::length(atlas.cornerNormals[3 * s + i] - atlas.cornerNormals[3 * t + j]) > 1e-3f;
      }
  return common == 2 && differ;
}

Agreement compare(const bake::BakeAtlas& atlas, const bake::TexelSamples& cpu, const bake::TexelSamples& dev) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : atlas.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double diagonal = glm::length(glm::dvec3(hi - lo));
  Agreement a;
  a.cpuCovered = cpu.covered;
  a.deviceCovered = dev.covered;
  for (uint32_t texel = 0; texel < atlas.texelCount(); ++texel) {
    const bool c = cpu.triangle[texel] != bake::kNoTriangle, d = dev.triangle[texel] != bake::kNoTriangle;
    a.onlyCpu += c && !d;
    a.onlyDevice += d && !c;
    a.roleMismatch += cpu.role[texel] != dev.role[texel];
    if (!c || !d) continue;
    ++a.compared;
    a.maxPosition = std::max(a.maxPosition, glm::length(glm::dvec3(cpu.position[texel] - dev.position[texel])) / diagonal);
    const double dn = glm::length(cpu.normal[texel] - dev.normal[texel]);
    const uint32_t tc = cpu.triangle[texel], td = dev.triangle[texel];
    if (tc != td && (shareACrease(atlas, tc, td) || degenerateIn3d(atlas, tc, diagonal) ||
                     degenerateIn3d(atlas, td, diagonal))) {
      ++a.ties;
      a.maxTieNormal = std::max(a.maxTieNormal, dn);
    } else {
      a.maxNormal = std::max(a.maxNormal, dn);
    }
  }
  return a;
}

class DeviceSamplesTest : public TexelRasterizerTest {
 protected:
  // Both paths on one atlas; the figures printed and checked against the contract.
  Agreement check(const std::string& what, const bake::BakeAtlas& atlas) {
    const auto t0 = std::chrono::steady_clock::now();
    const bake::TexelSamples cpu = bake::computeTexelSamples(atlas);
    const double cpuSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    DeviceSamplesStats stats;
    const bake::TexelSamples dev = deviceTexelSamples(ctx, rasterizer, atlas, &stats);
    const Agreement a = compare(atlas, cpu, dev);
    std::printf("%-44s %5ux%-5u covered cpu %8u device %8u, only cpu %u, only device %u, roles %u, "
                "max |dp| %.2e diag, max |dn| %.2e, ties %llu (max |dn| %.2e); cpu %.3f s, device %.3f s "
                "(%u tiles, %u outside patch)\n",
                what.c_str(), atlas.width, atlas.height, a.cpuCovered, a.deviceCovered, a.onlyCpu, a.onlyDevice,
                a.roleMismatch, a.maxPosition, a.maxNormal, (unsigned long long)a.ties, a.maxTieNormal,
                cpuSeconds, stats.seconds, stats.tiles, stats.outsidePatch);
    EXPECT_TRUE(stats.boundaryTexels) << what;
    EXPECT_GT(a.compared, 0u) << what;
    EXPECT_LE(a.maxPosition, 1e-4) << what;
    // Normals: the same interpolation in float; a texel centre on an edge shared by two triangles
    // may be taken from either, and fg_testpilot's corner normals differ across a few such edges
    // (6.7e-3 at the default budget).
    EXPECT_LE(a.maxNormal, 1e-2) << what;
    // Ties (printed; positions checked above) are texel centres on a crease edge or in slivers of
    // no 3D area: fg_testpilot's GMCG atlas has 5, with normals 0.63 apart; face atlases of the
    // unwelded meshes (fg_a4f_tanker) own many sliver texels, so their number is not bounded.
    return a;
  }
};

// Known answer: two 4 x 4 patches side by side sharing an invisible x1 cut (bake_test_util.h).
// Patch 0 maps texel (i, j) to (i / 4, 1 - j / 4, 0), patch 1 texel (i, j) to (1 + (i - 5) / 4, ...);
// all 50 texels covered, the cut's right column copies the left one.
TEST_F(DeviceSamplesTest, TwoPatchAtlasKnownAnswer) {
  const bake::BakeAtlas atlas = bake::test::twoPatchX1Atlas();
  DeviceSamplesStats stats;
  const bake::TexelSamples s = deviceTexelSamples(ctx, rasterizer, atlas, &stats);
  EXPECT_EQ(s.covered, 50u);
  EXPECT_EQ(s.bakeList.size(), 45u);
  EXPECT_EQ(stats.tiles, 1u);
  EXPECT_EQ(stats.outsidePatch, 0u);
  for (uint32_t j = 0; j < 5; ++j)
    for (uint32_t i = 0; i < 10; ++i) {
      const uint32_t texel = atlas.texelIndex(i, j);
      ASSERT_NE(s.triangle[texel], bake::kNoTriangle) << i << "," << j;
      const float x = i < 5 ? float(i) / 4 : 1.0f + float(i - 5) / 4;
      EXPECT_NEAR(s.position[texel].x, x, 1e-6f) << i << "," << j;
      EXPECT_NEAR(s.position[texel].y, 1.0f - float(j) / 4, 1e-6f) << i << "," << j;
      EXPECT_NEAR(s.normal[texel].z, 1.0f, 1e-6f);
      EXPECT_EQ(s.role[texel], i == 5 ? bake::TexelRole::kCopy : bake::TexelRole::kBaked) << i << "," << j;
      if (i == 5) {
        EXPECT_EQ(s.source[texel], atlas.texelIndex(4, j));
      }
    }
}

// Must-fail for the comparison: device samples of the same atlas with every UV moved by half a
// texel are a different inverse map, and the check must see it.
TEST_F(DeviceSamplesTest, HalfTexelShiftedUvsDisagree) {
  const core::PolygonSoup soup = core::readMesh(std::string(RA_SOURCE_DIR) + "/scenes/spot_quadrangulated.obj");
  const bake::BakeAtlas atlas = bake::facePatchAtlas(soup, 8);
  bake::BakeAtlas shifted = atlas;
  for (glm::vec2& uv : shifted.cornerUvs) uv.x = std::min(uv.x + 0.5f, float(atlas.width - 1));
  shifted.patches.clear();
  shifted.patches.push_back({0, 0, atlas.width, atlas.height});
  std::fill(shifted.trianglePatch.begin(), shifted.trianglePatch.end(), 0u);
  ASSERT_EQ(shifted.validate(), "");
  const Agreement a = compare(atlas, bake::computeTexelSamples(atlas), deviceTexelSamples(ctx, rasterizer, shifted));
  std::printf("half-texel shift: max |dp| %.2e diag, only cpu %u, only device %u\n", a.maxPosition, a.onlyCpu,
              a.onlyDevice);
  EXPECT_GT(a.maxPosition, 1e-4);
}

// `bake --texel-samples device` on the spot control mesh's GMCG atlas: the report names the path,
// and the analytic map (a smooth function of the sample points) matches the CPU default's within
// one 8-bit code everywhere (the sample points differ by float rounding only).
TEST_F(DeviceSamplesTest, BakeCommandDevicePathMatchesCpu) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_device_samples_bake").string();
  fs::remove_all(dir);
  std::ostringstream cpuArgs, devArgs;
  cpuArgs << "bake '" << RA_SOURCE_DIR << "/scenes/spot_control_mesh.obj' --maps analytic --texels 65536";
  devArgs << cpuArgs.str() << " --texel-samples device -o '" << dir << "/dev'";
  cpuArgs << " -o '" << dir << "/cpu'";
  ASSERT_EQ(runCli(cpuArgs.str()), 0) << cpuArgs.str();
  ASSERT_EQ(runCli(devArgs.str()), 0) << devArgs.str();
  const nlohmann::json cpu = readJson(dir + "/cpu/report.json"), dev = readJson(dir + "/dev/report.json");
  EXPECT_EQ(cpu["texel_samples"]["path"], "cpu");
  EXPECT_EQ(cpu["texel_samples"]["requested"], "cpu");
  EXPECT_EQ(dev["texel_samples"]["path"], "device");
  EXPECT_TRUE(dev["texel_samples"]["fallback"].is_null());
  EXPECT_EQ(cpu["atlas"]["covered_texels"], dev["atlas"]["covered_texels"]);
  const bake::Image a = bake::readImage(dir + "/cpu/analytic.png"), b = bake::readImage(dir + "/dev/analytic.png");
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  float worst = 0;
  size_t differing = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    worst = std::max(worst, std::abs(a.pixels[k] - b.pixels[k]));
    differing += a.pixels[k] != b.pixels[k];
  }
  std::printf("analytic.png %ux%u: %zu of %zu channel values differ, max %.1f codes; cpu %.3f s, device %.3f s\n",
              a.width, a.height, differing, a.pixels.size(), worst * 255.0f,
              cpu["texel_samples"]["seconds"].get<double>(), dev["texel_samples"]["seconds"].get<double>());
  EXPECT_LE(worst, 1.5f / 255.0f);
  EXPECT_LE(differing, a.pixels.size() / 1000);
}

// The sanitizer build (clang ASan + UBSan, 5-10x slower) runs the GMCG atlas comparison on the
// meshes under 900 faces only: it is there to find memory and UB defects in the same code paths,
// and the agreement figures over the whole corpus come from the release build. All computed
// atlases under ASan took 8 of the CI's 26 minutes (vox_bunny_9k alone 130 s).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RA_TEST_UNDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(RA_TEST_UNDER_ASAN)
constexpr bool kUnderSanitizers = true;
#else
constexpr bool kUnderSanitizers = false;
#endif
constexpr uint32_t kSanitizedAtlasFaces = 900;

// Every public corpus mesh (CATALOG.md), with its face count class.
struct CorpusMesh {
  const char* file;
  bool computedAtlas;  // <= 10k faces: the GMCG atlas too
};
constexpr CorpusMesh kCorpus[] = {
    {"assimp_human_cage.obj", true},        {"assimp_yxa_axe_cage.obj", true},
    {"bake_high_armadillo.obj", false},     {"bake_high_bunny.obj", false},
    {"fandisk_quads.obj", true},            {"fg_a4f_tanker.obj", false},
    {"fg_cg57_hd_86k.ply", false},          {"fg_testpilot.obj", true},
    {"horse_quad.obj", true},               {"igl_inspired_mesh_quads_conjugate.obj", true},
    {"osd_catmark_bishop.obj", true},       {"osd_catmark_car.obj", true},
    {"osd_catmark_nonman_edges.obj", true}, {"qf_armadillo_10k.obj", true},
    {"qf_bunny_5k.obj", true},              {"qf_demosthenes_6k.obj", true},
    {"qf_stanford_bunny_holes_4k.obj", true}, {"spot_control_mesh.obj", true},
    {"spot_quadrangulated.obj", true},      {"suzanne.obj", true},
    {"t2q_bunny_hr_33k.obj", false},        {"t2q_stanford_bunny_37k.obj", false},
    {"t2q_utah_teapot_tris.obj", true},     {"teapot_newell_r8.obj", true},
    {"vox_armadillo_225k.ply", false},      {"vox_bunny_9k.obj", true},
};

class CorpusSamples : public DeviceSamplesTest, public ::testing::WithParamInterface<CorpusMesh> {};

TEST_P(CorpusSamples, DeviceAgreesWithCpu) {
  const fs::path path = fs::path(RA_SHARED_DIR) / "corpus" / GetParam().file;
  if (!fs::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const core::PolygonSoup soup = core::readMesh(path.string());
  const uint32_t side = soup.faceCount() > 40000 ? 2 : 4;
  const Agreement face = check(std::string(GetParam().file) + " face atlas", bake::facePatchAtlas(soup, side));
  // Face patches are squares and triangles on the texel grid: both paths cover the same texels.
  EXPECT_EQ(face.onlyCpu, 0u);
  EXPECT_EQ(face.onlyDevice, 0u);
  EXPECT_EQ(face.roleMismatch, 0u);
  if (!GetParam().computedAtlas) return;
  if (kUnderSanitizers && soup.faceCount() > kSanitizedAtlasFaces) {
    std::printf("%s: GMCG atlas compared in the release build only (sanitizer build)\n", GetParam().file);
    return;
  }

  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(soup);
  const core::LayoutResult layout = core::computeLayout(mesh, {});
  ASSERT_EQ(layout.validate(), "") << GetParam().file;
  // The atlas stage's default budget, as `rectatlas bake` (at 2^18 texels the sizing MILP of
  // osd_catmark_bishop aborts inside Clp, an assertion of coinor-libclp: reported, not ours).
  const core::AtlasResult result = core::computeAtlas(layout, {});
  if (const std::string problem = result.validate(); !problem.empty()) {
    // bakeAtlasOf needs a valid atlas (and `bake` refuses this one, exit 2): the atlas stage's
    // defect, which tests/atlas own; the face atlas above was compared.
    std::printf("%s: GMCG atlas invalid (%s): not compared\n", GetParam().file, problem.c_str());
    return;
  }
  const bake::BakeAtlas atlas = bake::bakeAtlasOf(layout, result);
  const Agreement a = check(std::string(GetParam().file) + " GMCG atlas", atlas);
  // Computed UVs carry rounding: a texel centre within 1e-4 texel of a chart's edge is covered by
  // the CPU's tolerance and may be missed by the rasterizer's exact rule, or the reverse. Allowed
  // on at most 1 in 10^4 covered texels.
  EXPECT_LE(a.onlyCpu + a.onlyDevice, std::max(1u, a.cpuCovered / 10000)) << GetParam().file;
}

INSTANTIATE_TEST_SUITE_P(Corpus, CorpusSamples, ::testing::ValuesIn(kCorpus),
                         [](const ::testing::TestParamInfo<CorpusMesh>& param) {
                           std::string name = param.param.file;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
}  // namespace rectatlas::render::test
