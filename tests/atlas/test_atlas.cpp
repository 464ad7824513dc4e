// The atlas (paper §4-5): sizing -> parametrization -> packing. Exact UVs on a flat grid, six
// squares on a subdivided cube, validate() and no flip on small corpus meshes, must-fail cases.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "../mesh_builders.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/param/rectangle_map.h"

namespace rectatlas::core {
namespace {

struct Built {
  HalfedgeMesh mesh;
  LayoutResult layout;
};

std::unique_ptr<Built> layoutOf(const PolygonSoup& soup) {
  auto b = std::make_unique<Built>();
  b->mesh = HalfedgeMesh::build(soup);
  b->layout = computeLayout(b->mesh);
  EXPECT_EQ(b->layout.validate(), "");
  return b;
}

AtlasOptions perUnit(double texelsPerUnit) {
  AtlasOptions o;
  o.targets.texelsPerUnit = texelsPerUnit;
  return o;
}

TEST(RectangleMap, FlatGridIsTheIdentityUpToASymmetry) {
  const auto b = layoutOf(test::grid(4, 3));
  const AtlasResult A = computeAtlas(b->layout, perUnit(1));
  ASSERT_EQ(A.maps.patches.size(), 1u);
  const param::PatchMap& P = A.maps.patches[0];
  EXPECT_EQ(P.kind, param::PatchMapKind::Rectangle);
  EXPECT_EQ(std::min(P.m, P.n), 3);
  EXPECT_EQ(std::max(P.m, P.n), 4);
  EXPECT_EQ(P.vertexCount, 20u);
  EXPECT_EQ(P.triangleCount, 24u);
  EXPECT_EQ(P.flipped, 0u);
  EXPECT_EQ(param::validate(b->layout, A.sizes, A.maps), "");
  // Every vertex of a unit grid lands on an integer point (an isometry of the rectangle).
  for (uint32_t i = 0; i < P.vertexCount; ++i) {
    const Vec2d q = A.maps.uv[i];
    EXPECT_NEAR(q.x, std::round(q.x), 1e-9);
    EXPECT_NEAR(q.y, std::round(q.y), 1e-9);
  }
}

TEST(Atlas, FlatGridAtOneTexelPerUnitIsFiveByFourTexelsWithExactUvs) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasOptions o = perUnit(1);
  const AtlasResult A = computeAtlas(b->layout, o);
  EXPECT_EQ(A.validate(), "");
  ASSERT_EQ(A.rects.size(), 1u);
  const uint32_t w = A.packing.placements[0].rotated ? A.rects[0].h : A.rects[0].w;
  const uint32_t h = A.packing.placements[0].rotated ? A.rects[0].w : A.rects[0].h;
  EXPECT_EQ(std::min(w, h), 4u);
  EXPECT_EQ(std::max(w, h), 5u);
  const double W = A.packing.width, H = A.packing.height;
  EXPECT_EQ(A.stats.flipped, 0u);
  // Exact texel-centre UVs: 3D (i, j) goes to texel centre (x + 0.5 + s, y + 0.5 + t), with
  // (s, t) one of the isometries of the 4 x 3 grid onto its placed rectangle.
  const param::PatchMap& P = A.maps.patches[0];
  const pack::Placement& at = A.packing.placements[0];
  bool anyIsometry = false;
  for (int iso = 0; iso < 8 && !anyIsometry; ++iso) {
    bool all = true;
    for (uint32_t i = 0; i < P.vertexCount && all; ++i) {
      const Vec3d p = b->mesh.position(VertexId(A.maps.vertexOf[i]));
      double s = p.x, t = p.y;
      if (iso & 1) std::swap(s, t);
      if (iso & 2) s = double(w - 1) - s;
      if (iso & 4) t = double(h - 1) - t;
      const double u = (at.x + 0.5 + s) / W, v = (at.y + 0.5 + t) / H;
      all = std::abs(A.uv[i].x - u) < 1e-12 && std::abs(A.uv[i].y - v) < 1e-12;
    }
    anyIsometry = all;
  }
  EXPECT_TRUE(anyIsometry);
  EXPECT_NEAR(A.stats.r10, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.r90, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.mipsMean, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(A.stats.visibleCutRatio, 0.0);  // no interior arc
}

TEST(Atlas, SubdividedCubeGivesSixSquaresWithoutFlip) {
  const auto b = layoutOf(test::subdividedCube(4));
  ASSERT_EQ(b->layout.patchCount(), 6u);
  const AtlasResult A = computeAtlas(b->layout, perUnit(2));
  EXPECT_EQ(A.validate(), "");
  EXPECT_EQ(A.stats.flipped, 0u);
  for (const param::PatchMap& P : A.maps.patches) {
    EXPECT_EQ(P.kind, param::PatchMapKind::Rectangle);
    EXPECT_EQ(P.m, P.n);
    EXPECT_EQ(P.m, A.maps.patches[0].m);
  }
  EXPECT_DOUBLE_EQ(A.stats.visibleCutRatio, 0.0);  // every arc constraint kept
  EXPECT_NEAR(A.stats.r10, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.r90, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.mipsMean, 2.0, 1e-9);
}

TEST(Atlas, MustFailWhenAUvLeavesItsRectangle) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasResult A = computeAtlas(b->layout, perUnit(1));
  ASSERT_EQ(A.validate(), "");
  A.uv[0].x += 10.0 / A.packing.width;
  EXPECT_NE(A.validate(), "");
}

TEST(RectangleMap, MustFailOnAFlippedTriangle) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasResult A = computeAtlas(b->layout, perUnit(1));
  param::RectangleMaps& M = A.maps;
  M.patches[0].flipped = 1;
  EXPECT_NE(param::validate(b->layout, A.sizes, M), "");
  EXPECT_NE(A.validate(), "");
}

// validate() and no flip on small corpus meshes.
class AtlasCorpus : public ::testing::TestWithParam<const char*> {};

TEST_P(AtlasCorpus, ValidWithoutFlip) {
  const std::filesystem::path path =
      std::filesystem::path(RA_SHARED_DIR) / "corpus" / (std::string(GetParam()) + ".obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const auto b = layoutOf(readMesh(path.string()));
  AtlasOptions o;
  o.targets.texels = 1 << 18;
  const AtlasResult A = computeAtlas(b->layout, o);
  EXPECT_EQ(A.validate(), "");
  EXPECT_EQ(A.stats.flipped, 0u);
  EXPECT_EQ(A.maps.nonEmbeddable, 0u);
  if (std::string(GetParam()) == "qf_stanford_bunny_holes_4k") {
    EXPECT_GT(A.maps.boundingSquare, 0u);  // open patches that are not rectangles: no flip either
  }
  EXPECT_GT(A.packing.utilization(), 0.3);
  EXPECT_GE(A.stats.r10, 0.0);
  EXPECT_LE(A.stats.r10, 1.0);
  EXPECT_GE(A.stats.r90, 1.0);
  EXPECT_GE(A.stats.mipsMean, 2.0);
}

INSTANTIATE_TEST_SUITE_P(Small, AtlasCorpus,
                         ::testing::Values("spot_quadrangulated", "fandisk_quads", "qf_bunny_5k",
                                           "qf_stanford_bunny_holes_4k"));

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

// `rectatlas atlas` on spot: the report agrees with /work/shared/tools/uvmetrics.py on the
// written OBJ: flips and overlap exactly, the area-ratio percentiles (normalised by the totals)
// and the MIPS mean within 1e-9 relative (both compute them on the same triangles in texel
// space; only summation order differs).
TEST(AtlasCli, ReportAgreesWithUvmetrics) {
  namespace fs = std::filesystem;
  const fs::path mesh = fs::path(RA_SHARED_DIR) / "corpus" / "spot_quadrangulated.obj";
  const fs::path checker = fs::path(RA_SHARED_DIR) / "tools" / "uvmetrics.py";
  if (!fs::exists(mesh) || !fs::exists(checker)) GTEST_SKIP() << "no corpus mesh or checker";
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const fs::path dir = fs::temp_directory_path() / "rectatlas_test_atlas_cli";
  fs::create_directories(dir);
  const fs::path obj = dir / "spot.obj", report = dir / "spot.json", metrics = dir / "metrics.json";
  const std::string run = std::string("'") + RA_CLI + "' atlas '" + mesh.string() + "' -o '" +
                          obj.string() + "' --report '" + report.string() + "' --texels 262144 --png '" +
                          (dir / "spot.png").string() + "'";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const nlohmann::json r = readJson(report);
  EXPECT_TRUE(fs::exists(dir / "spot.png"));
  EXPECT_TRUE(r["atlas_valid"].get<bool>());
  EXPECT_TRUE(r["valid"].get<bool>());
  for (const char* key : {"flipped", "R10", "R90", "mips_mean", "mips_p90", "visible_cut_ratio",
                          "overlap_texels", "patches"})
    EXPECT_TRUE(r.contains(key)) << key;
  const std::string size = std::to_string(r["atlas"]["width"].get<int>()) + "x" +
                           std::to_string(r["atlas"]["height"].get<int>());
  const std::string check = "/usr/bin/python3 '" + checker.string() + "' '" + obj.string() +
                            "' --texture-size " + size + " --res 512 --overlap-res 1024 --out '" +
                            metrics.string() + "' >/dev/null";
  ASSERT_EQ(std::system(check.c_str()), 0) << check;
  const nlohmann::json m = readJson(metrics);
  EXPECT_EQ(r["flipped"].get<int>(), 0);
  EXPECT_EQ(m["flipped"].get<int>(), r["flipped"].get<int>());
  EXPECT_EQ(m["uv_negative_tris"].get<int>(), 0);
  EXPECT_EQ(m["overlap_texels"].get<int>(), r["overlap_texels"].get<int>());
  EXPECT_EQ(m["charts"].get<int>(), r["patches"].get<int>());
  EXPECT_EQ(m["triangles"].get<int>(), r["triangles"].get<int>());
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
  EXPECT_TRUE(near(m["R_p10"].get<double>(), r["r_p10"].get<double>()));
  EXPECT_TRUE(near(m["R_p90"].get<double>(), r["r_p90"].get<double>()));
  EXPECT_TRUE(near(m["mips_mean"].get<double>(), r["mips_mean"].get<double>()));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rectatlas::core
