// Known answers of the texture transfer (bake/texture_transfer.h; paper §6.1, Fig. 21): a cube whose
// old texture holds a smooth function of the 3D position, transferred into the atlas of a different
// mesh of the same cube, gives that function at every new texel within the bilinear-interpolation
// bound; a shifted old mesh must exceed the bound. Exact occupancies, bilinear lookup, wrapping,
// the closest-point query, MTL parsing, the OBJ + MTL + PNG path and its bad inputs.
#include <gtest/gtest.h>
#include <unistd.h>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "../mesh_builders.h"
#include "bake_test_util.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/texture_transfer.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::bake {
namespace {

namespace fs = std::filesystem;

// f_c(p) = 0.5 + 0.4 sin(k_c . p + phase_c): smooth, in [0.1, 0.9], a different wave per channel.
constexpr float kAmplitude = 0.4f;
const glm::vec3 kWave[3] = {{0.9f, 0.5f, 0.3f}, {-0.4f, 0.8f, 0.6f}, {0.5f, -0.3f, 0.9f}};
constexpr float kPhase[3] = {0.3f, 1.1f, -0.7f};

void wave(const glm::vec3& p, const glm::vec3&, float* out) {
  for (int c = 0; c < 3; ++c) out[c] = 0.5f + kAmplitude * std::sin(glm::dot(kWave[c], p) + kPhase[c]);
}

// The subdivided cube [0, 4]^3 with n x n quads per side (positions scaled from [0, n]^3).
core::PolygonSoup cube4(uint32_t n) {
  core::PolygonSoup soup = rectatlas::test::subdividedCube(n);
  for (core::Vec3d& p : soup.positions) p = p * (4.0 / n);
  return soup;
}

// OLD: the mesh of an atlas, its texture the baked wave, OBJ texture coordinates of its texel-centre
// UVs (texel_grid.h: vt = ((u + 0.5) / W, 1 - (v + 0.5) / H)).
TexturedMesh texturedOf(const BakeAtlas& atlas) {
  TexturedMesh old;
  old.mesh = {atlas.positions, atlas.triangles, {}};
  for (const glm::vec2 uv : atlas.cornerUvs)
    old.cornerTexcoords.emplace_back((uv.x + 0.5f) / float(atlas.width), 1.0f - (uv.y + 0.5f) / float(atlas.height));
  old.texture = bakeSurfaceFunction(atlas, computeTexelSamples(atlas), 3, wave);
  old.texturePath = "old (in memory)";
  return old;
}

// The bound on |transferred - f(p)|: OLD's texel grid is affine on each of its square faces with
// spacing h (world units per texel), so bilinear lookup errs by at most h^2 / 8 (|f_aa| + |f_bb|)
// along the face's orthonormal axes a, b; |f_aa| + |f_bb| <= A (|k.a|^2 + |k.b|^2) <= A |k|^2.
// Plus 1e-5 for float arithmetic (positions are exact to ~1e-6, |grad f| < 1).
double transferBound(double h, int c) {
  return h * h / 8.0 * kAmplitude * glm::dot(kWave[c], kWave[c]) + 1e-5;
}

struct Deviation {
  double worst[3] = {0, 0, 0};    // max |value - f| per channel over the baked texels
  double excess = 0;              // max over channels of worst / bound
};

Deviation deviation(const TexelSamples& s, const Image& image, double h) {
  Deviation d;
  for (uint32_t t : s.bakeList) {
    float expected[3];
    wave(s.position[t], s.normal[t], expected);
    for (int c = 0; c < 3; ++c) d.worst[c] = std::max(d.worst[c], double(std::abs(image.texel(t)[c] - expected[c])));
  }
  for (int c = 0; c < 3; ++c) d.excess = std::max(d.excess, d.worst[c] / transferBound(h, c));
  return d;
}

// OLD: 4 x 4 quads per cube side in a face atlas of 9 x 9 texels per quad (h = 1/8); NEW: 3 x 3
// quads per side (another mesh of the same surface, vertices at other places) in 11 x 11 texels.
struct CubePair {
  BakeAtlas oldAtlas = facePatchAtlas(cube4(4), 9);
  BakeAtlas newAtlas = facePatchAtlas(cube4(3), 11);
  TexelSamples newSamples = computeTexelSamples(newAtlas);
  static constexpr double kOldTexel = 1.0 / 8;
};

TEST(TextureTransfer, CubeIntoAnotherMeshsAtlasReproducesTheFunction) {
  const CubePair pair;
  const TexturedMesh old = texturedOf(pair.oldAtlas);
  ASSERT_EQ(old.texture.width, 90u);  // 96 faces in 10 x 10 slots of 9 x 9
  const TransferResult r = transferTexture(pair.newAtlas, pair.newSamples, old);
  const Deviation d = deviation(pair.newSamples, r.image, CubePair::kOldTexel);
  std::printf("cube transfer: worst error %.2e %.2e %.2e, bounds %.2e %.2e %.2e, misses %llu of %llu texels\n",
              d.worst[0], d.worst[1], d.worst[2], transferBound(CubePair::kOldTexel, 0),
              transferBound(CubePair::kOldTexel, 1), transferBound(CubePair::kOldTexel, 2),
              static_cast<unsigned long long>(r.stats.misses), static_cast<unsigned long long>(r.stats.texels));
  EXPECT_LE(d.excess, 1.0);
  // The signal varies far more than the bound, so the test cannot pass by a constant image.
  float lo = 1, hi = 0;
  for (uint32_t t : pair.newSamples.bakeList) lo = std::min(lo, r.image.texel(t)[0]), hi = std::max(hi, r.image.texel(t)[0]);
  EXPECT_GT(hi - lo, 0.5f);
  EXPECT_EQ(r.stats.texels, pair.newSamples.bakeList.size());
  EXPECT_EQ(r.stats.rays, 2 * r.stats.texels);
  // Occupancies (Fig. 21's figures): OLD 96 of 100 slots of 81 texels; NEW 54 faces of 121 texels
  // in an 8 x 7 grid of slots (88 x 77).
  EXPECT_DOUBLE_EQ(r.oldOccupancy, 96.0 * 81 / (90.0 * 90));
  EXPECT_EQ(pair.newAtlas.width, 88u);
  EXPECT_EQ(pair.newAtlas.height, 77u);
  EXPECT_DOUBLE_EQ(r.newOccupancy, 54.0 * 121 / (88.0 * 77));
}

TEST(TextureTransfer, ShiftedOldMeshExceedsTheBound) {
  const CubePair pair;
  TexturedMesh old = texturedOf(pair.oldAtlas);
  // Two old texels along x: faces x = 0 and x = 4 move 0.25 off, beyond the default cage
  // (0.02 x diagonal = 0.139), so their texels take the closest-point fallback.
  for (glm::vec3& p : old.mesh.positions) p.x += 0.25f;
  const TransferResult r = transferTexture(pair.newAtlas, pair.newSamples, old);
  const Deviation d = deviation(pair.newSamples, r.image, CubePair::kOldTexel);
  std::printf("shifted: worst error %.2e %.2e %.2e (%.0f x the bound), misses %llu\n", d.worst[0], d.worst[1],
              d.worst[2], d.excess, static_cast<unsigned long long>(r.stats.misses));
  EXPECT_GT(d.excess, 10.0);
  // The two x faces' covered texels at least: 2 sides x 9 faces x 11 x 11 minus shared edges.
  EXPECT_GT(r.stats.misses, 2u * 9 * 9 * 9);
}

TEST(TextureTransfer, SameBytesAtOneAndTwoThreads) {
  const CubePair pair;
  const TexturedMesh old = texturedOf(pair.oldAtlas);
  const auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    TransferOptions options;
    options.tileTexels = 13;
    return transferTexture(pair.newAtlas, pair.newSamples, old, options).image.pixels;
  };
  EXPECT_EQ(run(1), run(2));
}

TEST(TextureTransfer, BilinearLookupWrapsAndFollowsTheObjConvention) {
  // 2 x 2: row 0 (top) = 0, 1; row 1 (bottom) = 2, 3.
  Image image(2, 2, 1);
  image.pixels = {0, 1, 2, 3};
  float v = -1;
  sampleBilinear(image, {0.25, 0.75}, false, &v);  // top-left texel centre (v = 0 is the bottom)
  EXPECT_EQ(v, 0.0f);
  sampleBilinear(image, {0.75, 0.25}, false, &v);  // bottom-right
  EXPECT_EQ(v, 3.0f);
  sampleBilinear(image, {0.5, 0.5}, false, &v);
  EXPECT_EQ(v, 1.5f);
  sampleBilinear(image, {0.0, 0.75}, false, &v);  // halfway between column 1 (wrapped) and column 0
  EXPECT_EQ(v, 0.5f);
  sampleBilinear(image, {1.25, -0.25}, false, &v);  // repeat: (0.25, 0.75)
  EXPECT_EQ(v, 0.0f);
  sampleBilinear(image, {0.0, 0.75}, true, &v);  // clamp to edge: column 0 only
  EXPECT_EQ(v, 0.0f);
  sampleBilinear(image, {-3.0, 7.0}, true, &v);
  EXPECT_EQ(v, 0.0f);
}

TEST(TextureTransfer, OccupancyCountsTexelCentresUnderTriangles) {
  // A triangle through the centres of texels (0, 0), (3, 0), (0, 3) of a 4 x 4 texture: the
  // centres with i + j <= 3, boundary included: 10 of 16.
  const auto vt = [](double i, double j) { return glm::vec2(float((i + 0.5) / 4), float(1 - (j + 0.5) / 4)); };
  std::vector<glm::vec2> tri = {vt(0, 0), vt(3, 0), vt(0, 3)};
  EXPECT_DOUBLE_EQ(textureOccupancy(tri, 4, 4), 10.0 / 16);
  // Shifted by one tile and a half texture: repeat wraps it onto the same count.
  std::vector<glm::vec2> shifted = tri;
  for (glm::vec2& t : shifted) t += glm::vec2(1.5f, -2.0f);
  EXPECT_DOUBLE_EQ(textureOccupancy(shifted, 4, 4), 10.0 / 16);
  // With clamp, the part beyond the image covers nothing: shifted right by 2 texels, columns 2, 3.
  std::vector<glm::vec2> right = tri;
  for (glm::vec2& t : right) t.x += 0.5f;
  EXPECT_DOUBLE_EQ(textureOccupancy(right, 4, 4, true), 7.0 / 16);  // i' = i - 2 in {0, 1}: 4 + 3
  // The full square in two triangles: everything.
  std::vector<glm::vec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  EXPECT_DOUBLE_EQ(textureOccupancy(square, 4, 4), 1.0);
}

TEST(TextureTransfer, ClosestPointOnATriangle) {
  const RayScene scene(TriangleMesh{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}}, {{0, 1, 2}}, {}});
  RayHit h = scene.closestPoint({0.5f, 0.5f, 3}, 10);  // above the interior
  ASSERT_TRUE(h.hit);
  EXPECT_FLOAT_EQ(h.t, 3);
  EXPECT_NEAR(h.barycentric.y, 0.25, 1e-6);
  EXPECT_NEAR(h.barycentric.z, 0.25, 1e-6);
  h = scene.closestPoint({-1, -1, 0}, 10);  // beyond corner 0
  EXPECT_NEAR(h.t, std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(h.barycentric.x, 1, 1e-6);
  h = scene.closestPoint({2, 2, 0}, 10);  // beyond the hypotenuse, onto its midpoint
  EXPECT_NEAR(h.t, std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(h.barycentric.y, 0.5, 1e-6);
  EXPECT_NEAR(h.barycentric.z, 0.5, 1e-6);
  EXPECT_FALSE(scene.closestPoint({0.5f, 0.5f, 3}, 2.9f).hit);  // farther than the radius
}

TEST(TextureTransfer, MtlKeepsMapKdAfterItsOptions) {
  const std::vector<core::MtlMaterial> m = core::parseMtl(
      "# comment\nnewmtl plain\nKd 1 0 0\nnewmtl skin\nNs 10\nmap_Kd -s 2 2 1 -o 0.5 -clamp on  my skin.png  # c\n"
      "newmtl b\r\nmap_Kd -bm 0.5 -mm 0 1 tex/b.png\r\n",
      "x.mtl");
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].name, "plain");
  EXPECT_EQ(m[0].diffuseMap, "");
  EXPECT_EQ(m[1].diffuseMap, "my skin.png");
  EXPECT_TRUE(m[1].diffuseClamp);
  EXPECT_EQ(m[2].name, "b");
  EXPECT_EQ(m[2].diffuseMap, "tex/b.png");
  EXPECT_FALSE(m[2].diffuseClamp);
  try {
    core::parseMtl("Kd 1 1 1\nmap_Kd a.png\n", "bad.mtl");
    FAIL() << "map_Kd before newmtl must throw";
  } catch (const core::IoError& e) {
    EXPECT_STREQ(e.what(), "bad.mtl:2: map_Kd before any newmtl");
  }
  EXPECT_THROW(core::parseMtl("newmtl a\nmap_Kd -clamp on\n", "bad.mtl"), core::IoError);
}

// OLD as files: OBJ (fanned triangles, vt per corner) + MTL (map_Kd old.png) + 16-bit PNG.
fs::path writeOldFiles(const BakeAtlas& atlas, const std::string& name, bool withTexcoords = true) {
  // Per process: other worktrees run the same tests at the same time.
  const fs::path dir = fs::temp_directory_path() / ("rectatlas_test_transfer_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const TexturedMesh old = texturedOf(atlas);
  core::PolygonSoup soup;
  for (const glm::vec3& p : atlas.positions) soup.positions.push_back({p.x, p.y, p.z});
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    soup.addFace({atlas.triangles[t][0], atlas.triangles[t][1], atlas.triangles[t][2]});
    if (!withTexcoords) continue;
    for (int k = 0; k < 3; ++k) {
      soup.cornerTexcoords.push_back(uint32_t(soup.texcoords.size()));
      soup.texcoords.push_back({old.cornerTexcoords[3 * t + k].x, old.cornerTexcoords[3 * t + k].y});
    }
  }
  core::ObjWriteOptions options;
  options.mtlName = "old.mtl";
  options.diffuseMap = "old.png";
  core::writeObj(soup, (dir / "old.obj").string(), options);
  writeImage(old.texture, (dir / "old.png").string(), PixelFormat::kUint16);
  return dir;
}

TEST(TextureTransfer, ReadsObjMtlAndPngAndTransfers) {
  const CubePair pair;
  const fs::path dir = writeOldFiles(pair.oldAtlas, "files");
  const TexturedMesh old = readTexturedObj((dir / "old.obj").string());
  EXPECT_EQ(old.texturePath, (dir / "old.png").string());
  EXPECT_EQ(old.mesh.triangles.size(), pair.oldAtlas.triangleCount());
  const TransferResult r = transferTexture(pair.newAtlas, pair.newSamples, old);
  // The 16-bit PNG adds at most half a code (and 9 significant digits of vt next to nothing).
  const Deviation d = deviation(pair.newSamples, r.image, CubePair::kOldTexel);
  for (int c = 0; c < 3; ++c) EXPECT_LE(d.worst[c], transferBound(CubePair::kOldTexel, c) + 0.5 / 65535) << c;
  EXPECT_DOUBLE_EQ(r.oldOccupancy, 96.0 * 81 / (90.0 * 90));
  // --transfer-texture style override: the same image under another name.
  fs::copy_file(dir / "old.png", dir / "other.png");
  EXPECT_EQ(readTexturedObj((dir / "old.obj").string(), (dir / "other.png").string()).texture.pixels,
            old.texture.pixels);
  fs::remove_all(dir);
}

template <typename E>
void expectThrowNaming(const std::function<void()>& fn, const std::string& name) {
  try {
    fn();
    FAIL() << "expected an exception naming " << name;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
  }
}

TEST(TextureTransfer, BadInputNamesTheFile) {
  const BakeAtlas atlas = facePatchAtlas(cube4(1), 3);
  {
    const fs::path dir = writeOldFiles(atlas, "novt", false);
    const std::string obj = (dir / "old.obj").string();
    expectThrowNaming<core::InvalidInput>([&] { readTexturedObj(obj); }, obj);
    fs::remove_all(dir);
  }
  const fs::path dir = writeOldFiles(atlas, "bad");
  const std::string obj = (dir / "old.obj").string();
  fs::remove(dir / "old.png");
  expectThrowNaming<core::IoError>([&] { readTexturedObj(obj); }, (dir / "old.png").string());
  expectThrowNaming<core::IoError>([&] { readTexturedObj(obj, (dir / "none.png").string()); },
                                   (dir / "none.png").string());
  // An MTL without map_Kd, then one whose two materials use two textures.
  std::ofstream(dir / "old.mtl") << "newmtl rectatlas\nKd 1 1 1\n";
  expectThrowNaming<core::InvalidInput>([&] { readTexturedObj(obj); }, (dir / "old.mtl").string());
  fs::remove(dir / "old.mtl");
  expectThrowNaming<core::IoError>([&] { readTexturedObj(obj); }, (dir / "old.mtl").string());
  {
    std::ifstream in(obj);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t second = text.find("\nf ", text.find("\nf ") + 1);
    text.insert(second + 1, "usemtl other\n");
    std::ofstream(obj) << text;
    std::ofstream(dir / "old.mtl") << "newmtl rectatlas\nmap_Kd a.png\nnewmtl other\nmap_Kd b.png\n";
    expectThrowNaming<core::InvalidInput>([&] { readTexturedObj(obj); }, "2 different map_Kd");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rectatlas::bake
