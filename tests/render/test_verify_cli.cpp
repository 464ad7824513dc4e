// `rectatlas verify` end to end on lavapipe (issue 6 items 3, 4, 7): a unit cube whose six faces
// are patches of a real-looking atlas built here (texels on the patch grid, paper §5 and Fig. 13):
// five 32 x 32 faces and one 64 x 64 face, so the cube has invisible x1 cuts, x2 cuts around the
// fine face, one visible cut and T-nodes at its corners; copies paired by 3D position, x2
// midpoints between them. Unmodified, verify passes (exit 0); it must fail (exit 2) when one x1
// cut's texels are shifted by one texel, when the replication of one x2 cut is dropped, and when
// one patch's UVs are moved by half a texel in the OBJ, and (a two-patch strip at MIP level 1) when
// one patch is mis-aligned for level l: moved by one level-0 texel. (Dropping an x1 cut's replication cannot
// fail with an analytic signal: both sides are baked at the same 3D points and agree anyway; the
// bake tests cover it with noisy AO.) End to end: `rectatlas bake` of the spot control mesh, then
// verify on its mesh.obj, atlas.json and ao.png (and at MIP level 2, bake-all's default, with one x1
// cut shifted by a texel); and qf_bunny_5k at MIP level 2 with and without its padding offsets (pads).
// A quad hovering over the strip's cut hides it from the x1 camera's first placement: the camera
// moves and still judges the cut (a defect it sees must fail); hidden from every placement, the
// frames are counted unseen and not judged.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/render/analytic.h"
#include "rectatlas/render/image_diff.h"
#include "render_test_util.h"
#include "../scratch_dir.h"

namespace rectatlas::render::test {
namespace {

struct CliResult {
  int exitCode = -1;
  std::string output;
};

CliResult run(const std::string& args) {
  const std::string command = "'" + std::string(RA_CLI) + "' " + args + " 2>&1";
  CliResult result;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  char chunk[4096];
  while (size_t n = std::fread(chunk, 1, sizeof chunk, pipe)) result.output.append(chunk, n);
  const int status = pclose(pipe);
  if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
  return result;
}

struct CubeDefects {
  bool shiftX1Cut = false;       // first x1 cut: texel k of side a paired with texel k + 1 of side b
  bool dropX2Replication = false;  // first x2 cut: no copies, no midpoints
  bool moveFaceUvs = false;      // face 0's vt moved by half a texel in u
};

struct Face {
  glm::dvec3 origin, ex, ey;
  uint32_t m = 32;  // parametric size: (m + 1)^2 texels
  uint32_t x = 0;   // first texel column
};

// Writes DIR/cube.obj and DIR/atlas.json.
void writeCube(const std::string& dir, const CubeDefects& defects) {
  std::vector<Face> faces = {
      {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, 32},  // z = 0
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, 32},  // z = 1
      {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, 64},  // y = 0, the fine face: x2 cuts to its 4 neighbours
      {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}, 32},  // y = 1
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 32},  // x = 0
      {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 32},  // x = 1
  };
  uint32_t W = 0, H = 0;
  for (Face& f : faces) f.x = W, W += f.m + 1, H = std::max(H, f.m + 1);
  const auto key = [](glm::dvec3 p) {
    return std::array<long long, 3>{std::llround(p.x * 1e6), std::llround(p.y * 1e6), std::llround(p.z * 1e6)};
  };
  // OBJ: 4 x 4 quads per face (conforming across faces), vertices welded by position.
  constexpr uint32_t g = 4;
  std::ostringstream obj;
  obj.precision(10);
  std::map<std::array<long long, 3>, uint32_t> vertexOf;
  std::vector<std::string> faceLines;
  uint32_t vt = 0;
  for (uint32_t fi = 0; fi < faces.size(); ++fi) {
    const Face& f = faces[fi];
    std::vector<uint32_t> vid, tid;
    for (uint32_t b = 0; b <= g; ++b)
      for (uint32_t a = 0; a <= g; ++a) {
        const double s = double(a) / g, t = double(b) / g;
        const glm::dvec3 p = f.origin + s * f.ex + t * f.ey;
        auto [it, fresh] = vertexOf.emplace(key(p), uint32_t(vertexOf.size() + 1));
        if (fresh) obj << "v " << p.x << " " << p.y << " " << p.z << "\n";
        vid.push_back(it->second);
        double u = f.x + f.m * s, v = f.m * (1.0 - t);  // texel-centre units, row 0 at the top
        if (defects.moveFaceUvs && fi == 0) u += 0.5;
        obj << "vt " << (u + 0.5) / W << " " << 1.0 - (v + 0.5) / H << "\n";
        tid.push_back(++vt);
      }
    for (uint32_t b = 0; b < g; ++b)
      for (uint32_t a = 0; a < g; ++a) {
        std::ostringstream line;
        line << "f";
        for (uint32_t c : {b * (g + 1) + a, b * (g + 1) + a + 1, (b + 1) * (g + 1) + a + 1, (b + 1) * (g + 1) + a})
          line << " " << vid[c] << "/" << tid[c];
        faceLines.push_back(line.str());
      }
  }
  for (const std::string& l : faceLines) obj << l << "\n";
  std::ofstream(dir + "/cube.obj") << obj.str();

  // Boundary texels by 3D position.
  std::map<std::array<long long, 3>, std::vector<std::pair<uint32_t, uint32_t>>> texelsAt;  // (face, texel)
  for (uint32_t fi = 0; fi < faces.size(); ++fi) {
    const Face& f = faces[fi];
    for (uint32_t j = 0; j <= f.m; ++j)
      for (uint32_t i = 0; i <= f.m; ++i) {
        if (i != 0 && j != 0 && i != f.m && j != f.m) continue;
        const glm::dvec3 p = f.origin + (double(i) / f.m) * f.ex + (1.0 - double(j) / f.m) * f.ey;
        texelsAt[key(p)].push_back({fi, j * W + f.x + i});
      }
  }
  struct CutOut {
    std::string kind;
    uint32_t a = 0, b = 0;
    std::vector<std::pair<uint32_t, uint32_t>> copies;
    std::vector<std::array<uint32_t, 3>> midpoints;
  };
  std::map<std::pair<uint32_t, uint32_t>, CutOut> cuts;  // (coarse or lower face, other face)
  for (const auto& [k, list] : texelsAt)
    for (size_t x = 0; x < list.size(); ++x)
      for (size_t y = x + 1; y < list.size(); ++y) {
        auto [fa, ta] = list[x];
        auto [fb, tb] = list[y];
        if (faces[fa].m > faces[fb].m || (faces[fa].m == faces[fb].m && fa > fb)) std::swap(fa, fb), std::swap(ta, tb);
        CutOut& c = cuts[{fa, fb}];
        c.a = fa, c.b = fb;
        c.kind = faces[fa].m == faces[fb].m ? "x1" : "x2";
        c.copies.push_back({ta, tb});
      }
  cuts[{3, 4}].kind = "visible";  // y = 1 against x = 0
  for (auto& [pair, c] : cuts) {
    if (c.kind == "visible") c.copies.clear();
    if (c.kind != "x2") continue;
    std::set<uint32_t> fine;
    for (const auto& copy : c.copies) fine.insert(copy.second);
    const Face& f = faces[c.b];
    for (uint32_t j = 0; j <= f.m; ++j)
      for (uint32_t i = 0; i <= f.m; ++i) {
        const uint32_t t = j * W + f.x + i;
        if (fine.count(t) || (i != 0 && j != 0 && i != f.m && j != f.m)) continue;
        if (i > 0 && i < f.m && fine.count(t - 1) && fine.count(t + 1)) c.midpoints.push_back({t, t - 1, t + 1});
        else if (j > 0 && j < f.m && fine.count(t - W) && fine.count(t + W)) c.midpoints.push_back({t, t - W, t + W});
      }
  }
  bool shifted = false, dropped = false;
  nlohmann::json cutsJson = nlohmann::json::array();
  for (auto& [pair, c] : cuts) {
    if (defects.shiftX1Cut && !shifted && c.kind == "x1") {
      std::sort(c.copies.begin(), c.copies.end());
      for (size_t k = 0; k + 1 < c.copies.size(); ++k) c.copies[k].second = c.copies[k + 1].second;
      c.copies.pop_back();
      shifted = true;
    }
    if (defects.dropX2Replication && !dropped && c.kind == "x2") {
      c.copies.clear(), c.midpoints.clear();
      dropped = true;
    }
    nlohmann::json copies = nlohmann::json::array(), midpoints = nlohmann::json::array();
    for (const auto& copy : c.copies) copies.push_back({copy.first, copy.second});
    for (const auto& m : c.midpoints) midpoints.push_back({m[0], m[1], m[2]});
    cutsJson.push_back({{"kind", c.kind}, {"patch_a", c.a}, {"patch_b", c.b}, {"copies", copies}, {"midpoints", midpoints}});
  }
  nlohmann::json patches = nlohmann::json::array();
  for (const Face& f : faces) patches.push_back({{"x", f.x}, {"y", 0}, {"w", f.m + 1}, {"h", f.m + 1}});
  const nlohmann::json atlas = {{"format", "rectatlas-atlas"}, {"version", 1}, {"mesh", "cube.obj"},
                                {"width", W}, {"height", H}, {"mip_level", 0},
                                {"patches", patches}, {"cuts", cutsJson}};
  std::ofstream(dir + "/atlas.json") << atlas.dump(1) << "\n";
}

class VerifyCli : public VulkanTest {
 protected:
  // Writes the cube with `defects`, runs verify on it, returns the exit code; *report gets the JSON.
  int verify(const std::string& name, const CubeDefects& defects, nlohmann::json* report, const std::string& extra = "") {
    const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_" + name).string();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    writeCube(dir, defects);
    const CliResult r = run("verify '" + dir + "/cube.obj' --atlas '" + dir + "/atlas.json' -o '" + dir + "/out' " + extra);
    std::printf("%s: exit %d: %s", name.c_str(), r.exitCode, r.output.c_str());
    std::ifstream in(dir + "/out/report.json");
    if (in) *report = nlohmann::json::parse(in);
    return r.exitCode;
  }
};

void printKinds(const nlohmann::json& report) {
  for (const char* kind : {"x1", "x2", "visible", "t_node", "whole"}) {
    const nlohmann::json& k = report["kinds"][kind];
    std::printf("  %-8s cameras %d band p99 %.5f max %.5f interior p99 %.5f max %.5f jump p99 %.5f, interior diff "
                "p99 %.5f; texture space max %s; %.2f s%s\n",
                kind, k["cameras"].get<int>(), k["band_p99"].get<double>(), k["band_max"].get<double>(),
                k["interior_p99"].get<double>(), k["interior_max"].get<double>(), k["jump_p99"].get<double>(),
                k["interior_difference_p99"].get<double>(),
                k.contains("texture_space_max") ? std::to_string(k["texture_space_max"].get<double>()).c_str() : "-",
                k["seconds"].get<double>(), k["passed"].get<bool>() ? "" : " FAILED");
  }
}

TEST_F(VerifyCli, UnmodifiedCubePasses) {
  nlohmann::json report;
  ASSERT_EQ(verify("ok", {}, &report, "--validation"), 0);
  printKinds(report);
  EXPECT_TRUE(report["passed"].get<bool>());
  EXPECT_EQ(report["patches"], 6);
  EXPECT_EQ(report["cuts"], 12);
  // 12 cube edges of 4 mesh edges each.
  EXPECT_EQ(report["seam_edges"], 48);
  const nlohmann::json& ts = report["texture_space"];
  EXPECT_EQ(ts["x1"]["edges"], 28);  // 7 x1 cuts
  EXPECT_EQ(ts["x2"]["edges"], 16);
  EXPECT_EQ(ts["visible"]["edges"], 4);
  EXPECT_EQ(ts["x1"]["max"], 0.0);
  EXPECT_LE(ts["x2"]["max"].get<double>(), 0.5);
  EXPECT_TRUE(ts["passed"].get<bool>());
  for (const char* kind : {"x1", "x2", "visible", "t_node"}) {
    EXPECT_GE(report["kinds"][kind]["cameras"].get<int>(), 1) << kind;
    EXPECT_GT(report["kinds"][kind]["frames_with_band"].get<int>(), 0) << kind;
  }
  EXPECT_TRUE(report["kinds"]["x1"]["gated"].get<bool>());
  EXPECT_FALSE(report["kinds"]["visible"]["gated"].get<bool>());
  EXPECT_EQ(report["kinds"]["whole"]["cameras"], 1);
  // Every camera wrote its three images.
  for (const nlohmann::json& camera : report["cameras"])
    for (const nlohmann::json& frame : camera["frames"]) {
      const std::string base = (rectatlas::test::scratchPath("rectatlas_verify_ok") / "out" /
                                frame["name"].get<std::string>()).string();
      for (const char* suffix : {"_render.png", "_reference.png", "_heat.png"})
        EXPECT_TRUE(std::filesystem::exists(base + suffix)) << base << suffix;
    }
}

TEST_F(VerifyCli, MustFailShiftedX1CutTexels) {
  nlohmann::json report;
  CubeDefects d;
  d.shiftX1Cut = true;
  EXPECT_EQ(verify("shift", d, &report, "--no-images"), 2);
  printKinds(report);
  EXPECT_FALSE(report["passed"].get<bool>());
  EXPECT_FALSE(report["texture_space"]["x1"]["passed"].get<bool>());
  EXPECT_FALSE(report["kinds"]["x1"]["passed"].get<bool>());
}

TEST_F(VerifyCli, MustFailDroppedX2Replication) {
  nlohmann::json report;
  CubeDefects d;
  d.dropX2Replication = true;
  EXPECT_EQ(verify("drop", d, &report, "--no-images"), 2);
  printKinds(report);
  EXPECT_FALSE(report["passed"].get<bool>());
  EXPECT_FALSE(report["texture_space"]["x2"]["passed"].get<bool>());
}

TEST_F(VerifyCli, MustFailPatchUvsMovedByHalfATexel) {
  nlohmann::json report;
  CubeDefects d;
  d.moveFaceUvs = true;
  EXPECT_EQ(verify("move", d, &report, "--no-images"), 2);
  printKinds(report);
  EXPECT_FALSE(report["passed"].get<bool>());
  EXPECT_GT(report["uv_outside_patch_triangles"].get<int>(), 0);
  // Not only the description check: the seams themselves show it, in texture space and rendered.
  EXPECT_FALSE(report["texture_space"]["passed"].get<bool>());
  EXPECT_GT(report["kinds"]["x1"]["failed_frames"].get<int>() + report["kinds"]["x2"]["failed_frames"].get<int>(), 0);
}

// Two patches A = [0,1] x [0,1] and B = [1,2] x [0,1] at z = 0 sharing the invisible x1 cut x = 1,
// atlas at MIP level l = 1 as bake/atlas_bake.h lays it out: each patch m x m level-1 texels, a
// level-0 rectangle of (m + 1) 2 texels a side, the boundary along level-0 texel edges (u = x0 + 0.5
// + 2 s' - 0.5 for s' in [0, m]) with one padding layer outside it, and across the cut A's padding
// column copies B's first inside column and B's padding A's last inside column (rows along the arc;
// the arc ends are on the mesh boundary: no corner copies). The image has two spare columns so that
// `shiftB` = 1 can move patch B (rectangle, UVs and copies) by one level-0 texel: its corners stay on
// level-0 texel edges, the 3D points of its copies are unchanged, but it is no longer on the level-1
// grid (DESIGN.md: "mis-align for MIP level l"). Writes DIR/strip.obj and DIR/atlas.json.
// occluderHeight != 0: a third patch, one quad [x - 0.5, x + 0.5] x [-0.5, 1.5] at z =
// occluderHeight (its own 4 x 4 texel rectangle below the strip's, no cuts), x = occluderX: over
// the cut by default; shiftCopies: the
// cut's copies on B's side taken one row further along the arc (the last row dropped).
void writeMipStrip(const std::string& dir, uint32_t shiftB, double occluderHeight = 0.0, bool shiftCopies = false,
                   double occluderX = 1.0) {
  constexpr uint32_t m = 8, S = 2, g = 4, side = (m + 1) * S;
  const uint32_t W = 2 * side + 2, H = occluderHeight != 0.0 ? side + 4 : side;
  const uint32_t ax = 0, bx = side + shiftB;
  std::ostringstream obj;
  obj.precision(10);
  std::map<std::pair<long long, long long>, uint32_t> vertexOf;
  std::vector<std::string> faceLines;
  uint32_t vt = 0;
  for (const auto& [x0, ox] : {std::pair<uint32_t, double>{ax, 0.0}, std::pair<uint32_t, double>{bx, 1.0}}) {
    std::vector<uint32_t> vid, tid;
    for (uint32_t b = 0; b <= g; ++b)
      for (uint32_t a = 0; a <= g; ++a) {
        const double s = double(a) / g, t = double(b) / g;
        auto [it, fresh] = vertexOf.emplace(std::pair{std::llround((ox + s) * 1e6), std::llround(t * 1e6)},
                                            uint32_t(vertexOf.size() + 1));
        if (fresh) obj << "v " << ox + s << " " << t << " 0\n";
        vid.push_back(it->second);
        const double u = x0 + S * (0.5 + m * s) - 0.5, v = S * (0.5 + m * (1.0 - t)) - 0.5;  // row 0 at the top
        obj << "vt " << (u + 0.5) / W << " " << 1.0 - (v + 0.5) / H << "\n";
        tid.push_back(++vt);
      }
    for (uint32_t b = 0; b < g; ++b)
      for (uint32_t a = 0; a < g; ++a) {
        std::ostringstream line;
        line << "f";
        for (uint32_t c : {b * (g + 1) + a, b * (g + 1) + a + 1, (b + 1) * (g + 1) + a + 1, (b + 1) * (g + 1) + a})
          line << " " << vid[c] << "/" << tid[c];
        faceLines.push_back(line.str());
      }
  }
  nlohmann::json patches = {{{"x", ax}, {"y", 0}, {"w", side}, {"h", side}}, {{"x", bx}, {"y", 0}, {"w", side}, {"h", side}}};
  if (occluderHeight != 0.0) {
    const uint32_t first = uint32_t(vertexOf.size() + 1);
    for (const auto& [x, y] : {std::pair{-0.5, -0.5}, std::pair{0.5, -0.5}, std::pair{0.5, 1.5}, std::pair{-0.5, 1.5}})
      obj << "v " << occluderX + x << " " << y << " " << occluderHeight << "\n";
    for (const auto& [u, v] : {std::pair{0.5, 2.5}, std::pair{2.5, 2.5}, std::pair{2.5, 0.5}, std::pair{0.5, 0.5}})
      obj << "vt " << (u + 0.5) / W << " " << 1.0 - (side + v + 0.5) / H << "\n";
    std::ostringstream line;
    line << "f";
    for (uint32_t c = 0; c < 4; ++c) line << " " << first + c << "/" << vt + 1 + c;
    faceLines.push_back(line.str());
    patches.push_back({{"x", 0}, {"y", side}, {"w", 4}, {"h", 4}});
  }
  for (const std::string& l : faceLines) obj << l << "\n";
  std::ofstream(dir + "/strip.obj") << obj.str();
  const uint32_t aIn = ax + m * S, aPad = aIn + 1, bPad = bx, bIn = bx + 1;
  const uint32_t along = shiftCopies ? 1 : 0;
  nlohmann::json copies = nlohmann::json::array();
  for (uint32_t j = 1; j + along <= m * S; ++j) {
    copies.push_back({j * W + aPad, (j + along) * W + bIn});
    copies.push_back({j * W + aIn, (j + along) * W + bPad});
  }
  const nlohmann::json atlas = {
      {"format", "rectatlas-atlas"}, {"version", 1}, {"mesh", "strip.obj"}, {"width", W}, {"height", H},
      {"mip_level", 1}, {"patches", patches},
      {"cuts", {{{"kind", "x1"}, {"patch_a", 0}, {"patch_b", 1}, {"copies", copies}, {"midpoints", nlohmann::json::array()}}}}};
  std::ofstream(dir + "/atlas.json") << atlas.dump(1) << "\n";
}

nlohmann::json verifyMipStrip(const std::string& name, uint32_t shiftB, int* exitCode, double occluderHeight = 0.0,
                              bool shiftCopies = false, double occluderX = 1.0) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_" + name).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  writeMipStrip(dir, shiftB, occluderHeight, shiftCopies, occluderX);
  std::ostringstream args;
  args << "verify '" << dir << "/strip.obj' --atlas '" << dir << "/atlas.json' -o '" << dir << "/out' --no-images";
  const CliResult r = run(args.str());
  std::printf("%s: exit %d: %s", name.c_str(), r.exitCode, r.output.c_str());
  *exitCode = r.exitCode;
  std::ifstream in(dir + "/out/report.json");
  return in ? nlohmann::json::parse(in) : nlohmann::json();
}

// Frames of invisible-cut cameras by (level, invisible).
std::map<std::pair<int, bool>, int> framesByLevel(const nlohmann::json& report) {
  std::map<std::pair<int, bool>, int> out;
  for (const nlohmann::json& camera : report["cameras"])
    for (const nlohmann::json& frame : camera["frames"])
      if (camera["kind"] == "x1") ++out[{frame["level"].get<int>(), frame["invisible"].get<bool>()}];
  return out;
}

TEST_F(VerifyCli, MipLevelOneStripPasses) {
  int exitCode = -1;
  const nlohmann::json report = verifyMipStrip("mip_strip", 0, &exitCode);
  ASSERT_EQ(exitCode, 0);
  printKinds(report);
  EXPECT_TRUE(report["passed"].get<bool>());
  EXPECT_EQ(report["mip_level"], 1);
  EXPECT_EQ(report["texture_space"]["levels"], 2);
  EXPECT_EQ(report["texture_space"]["x1"]["max"], 0.0);
  const auto frames = framesByLevel(report);
  EXPECT_GT(frames.count({1, true}) ? frames.at({1, true}) : 0, 0);
  EXPECT_EQ(frames.count({0, false}) + frames.count({1, false}), 0u);
}

TEST_F(VerifyCli, MustFailPatchMisalignedForMipLevelL) {
  int exitCode = -1;
  const nlohmann::json report = verifyMipStrip("mip_strip_misaligned", 1, &exitCode);
  EXPECT_EQ(exitCode, 2);
  printKinds(report);
  EXPECT_FALSE(report["passed"].get<bool>());
  // Level 0 is still seamless (the copies pair the same 3D points): the failure is level l's.
  EXPECT_FALSE(report["texture_space"]["x1"]["passed"].get<bool>());
  EXPECT_NE(report["texture_space"]["first_failure"].get<std::string>().find("MIP level 1"), std::string::npos)
      << report["texture_space"]["first_failure"];
  const auto frames = framesByLevel(report);
  EXPECT_EQ(frames.count({0, false}), 0u) << "a level-0 frame failed";
  EXPECT_GT(frames.count({1, false}) ? frames.at({1, false}) : 0, 0) << "no level-1 frame failed";
}

// Frames of the x1 cameras by name.
std::map<std::string, nlohmann::json> x1Frames(const nlohmann::json& report) {
  std::map<std::string, nlohmann::json> out;
  for (const nlohmann::json& camera : report["cameras"])
    if (camera["kind"] == "x1")
      for (const nlohmann::json& frame : camera["frames"]) out[frame["name"].get<std::string>()] = frame;
  return out;
}

// An unseen cut moves the camera (issue 7; cmd_verify.cpp edgePlacements): the strip with a quad
// hovering 1 unit over its cut. The x1 camera's first placement at 32 px per texel (texel 1/16,
// half-view 0.25, near plane 2 in front) sees only the quad: no band; its "near" placement (near
// plane 0.5 in front) clips the quad and sees exactly the band of the same atlas with the quad
// moved 4 units aside (out of every camera's view); at 256
// and 1024 px per texel the first placement's near plane (0.25, 0.0625) already clips the quad.
// A quad 0.002 over the cut is in front of every placement: its frames are unseen, counted and
// not judged, and the texture-space check still passes.
TEST_F(VerifyCli, OccludedCutMovesTheCamera) {
  int exitCode = -1;
  const nlohmann::json plain = verifyMipStrip("mip_strip_aside", 0, &exitCode, 1.0, false, 5.0);
  ASSERT_EQ(exitCode, 0);
  const nlohmann::json report = verifyMipStrip("mip_strip_occluded", 0, &exitCode, 1.0);
  ASSERT_EQ(exitCode, 0);
  printKinds(report);
  EXPECT_EQ(report["patches"], 3);
  const nlohmann::json& x1 = report["kinds"]["x1"];
  EXPECT_EQ(x1["cameras"], 2);
  EXPECT_EQ(x1["moved_cameras"], 2);
  EXPECT_EQ(x1["moved_frames"], 4);       // 2 cameras x levels 0, 1 at 32 px per texel
  EXPECT_EQ(x1["placements_retried"], 2);
  EXPECT_EQ(x1["unseen_frames"], 0);
  EXPECT_EQ(x1["unseen_cameras"], 0);
  EXPECT_EQ(x1["failed_frames"], 0);
  EXPECT_EQ(plain["kinds"]["x1"]["moved_frames"], 0);
  EXPECT_EQ(plain["kinds"]["x1"]["placements_retried"], 0);
  const auto frames = x1Frames(report), plainFrames = x1Frames(plain);
  ASSERT_EQ(frames.size(), 12u);
  for (const auto& [name, frame] : frames) {
    const bool at32 = frame["pixels_per_texel"] == 32;
    EXPECT_EQ(frame["placement"], at32 ? "near" : "mid") << name;
    EXPECT_FALSE(frame["unseen"].get<bool>()) << name;
    EXPECT_TRUE(frame["invisible"].get<bool>()) << name;
    // The fallback sees what the camera sees with the quad aside: the same band.
    EXPECT_EQ(frame["band"]["count"], plainFrames.at(name)["band"]["count"]) << name;
    EXPECT_EQ(frame["band"]["p99"], plainFrames.at(name)["band"]["p99"]) << name;
    EXPECT_EQ(frame["band"]["max"], plainFrames.at(name)["band"]["max"]) << name;
  }
  EXPECT_EQ(frames.at("x1_0_ppt32_L0")["band"]["count"], 768);  // 192 rows of the strip, 2 + 2 pixels
  EXPECT_EQ(frames.at("x1_0_ppt256_L0")["band"]["count"], 1024);

  const nlohmann::json hidden = verifyMipStrip("mip_strip_hidden", 0, &exitCode, 0.002);
  EXPECT_EQ(exitCode, 0);
  const nlohmann::json& h = hidden["kinds"]["x1"];
  EXPECT_EQ(h["unseen_frames"], 12);
  EXPECT_EQ(h["unseen_cameras"], 2);
  EXPECT_EQ(h["frames_with_band"], 0);
  EXPECT_EQ(h["failed_frames"], 0);
  EXPECT_TRUE(hidden["texture_space"]["x1"]["passed"].get<bool>());
  for (const auto& [name, frame] : x1Frames(hidden)) EXPECT_TRUE(frame["unseen"].get<bool>()) << name;
}

// Must-fail: the cut seen by the fallback placement is still judged. The occluded strip with B's
// copies one row along the arc fails (exit 2) in texture space and in the rendered band of the
// "near" frames at 32 px per texel.
TEST_F(VerifyCli, MustFailDefectSeenByTheFallbackPlacement) {
  int exitCode = -1;
  const nlohmann::json report = verifyMipStrip("mip_strip_occluded_shifted", 0, &exitCode, 1.0, true);
  EXPECT_EQ(exitCode, 2);
  printKinds(report);
  EXPECT_FALSE(report["texture_space"]["x1"]["passed"].get<bool>());
  int failedNear = 0;
  for (const auto& [name, frame] : x1Frames(report)) {
    if (frame["pixels_per_texel"] != 32) continue;
    EXPECT_EQ(frame["placement"], "near") << name;
    if (!frame["invisible"].get<bool>()) ++failedNear;
  }
  EXPECT_GT(failedNear, 0);
  EXPECT_GT(report["kinds"]["x1"]["failed_frames"].get<int>(), 0);
}

// `bake --maps analytic` writes verify's reference signal: at interior texels of the z = 1 face,
// the 8-bit code of analyticSignal at the texel's surface point with the wave of 24 texels per
// period of the median texel (1/32 here), within one code (the bake interpolates positions).
TEST_F(VerifyCli, BakeWritesTheAnalyticMap) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_bake").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  writeCube(dir, {});
  const CliResult r = run("bake '" + dir + "/cube.obj' --atlas 230x65 --maps analytic -o '" + dir + "/baked'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const HostImage image = readImageFile(dir + "/baked/analytic.png");
  ASSERT_EQ(image.width, 230u);
  ASSERT_EQ(image.height, 65u);
  const glm::vec3 k = glm::normalize(glm::vec3(1.0f, 0.8f, 0.6f)) * (6.2831853f / (24.0f / 32.0f));
  int checked = 0;
  for (uint32_t j = 1; j < 32; j += 3)
    for (uint32_t i = 1; i < 32; i += 3) {
      const glm::vec3 p(float(i) / 32.0f, 1.0f - float(j) / 32.0f, 1.0f);  // face 1 starts at column 33
      const glm::vec4 expected = analyticSignal(p, k), got = image.at(33 + i, j);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c] * 255.0f, expected[c] * 255.0f, 1.0f) << i << "," << j;
      ++checked;
    }
  EXPECT_EQ(checked, 121);
}

// Must-fail input for verify: DIR/D/atlas.json with the first x1 cut of at least 4 copies
// getting side b shifted by one along the arc, written to DIR/D/shifted.json; returns the atlas
// JSON read (false when it has no such cut).
bool writeShiftedX1Cut(const std::string& dir, nlohmann::json* atlas) {
  std::ifstream atlasIn(dir + "/D/atlas.json");
  *atlas = nlohmann::json::parse(atlasIn);
  for (nlohmann::json& cut : (*atlas)["cuts"]) {
    if (cut["kind"] != "x1" || cut["copies"].size() < 4) continue;
    nlohmann::json& copies = cut["copies"];
    for (size_t k = 0; k + 1 < copies.size(); ++k) copies[k][1] = copies[k + 1][1];
    copies.erase(copies.size() - 1);
    std::ofstream(dir + "/D/shifted.json") << atlas->dump() << "\n";
    return true;
  }
  return false;
}

// End to end on a real GMCG atlas (issue 6 item 4): `rectatlas bake` of the spot control mesh
// writes mesh.obj, atlas.json (invisible x1 cuts with their copies, visible cuts) and ao.png;
// verify passes on them (exit 0), ao.png's x1 copies are exact in texture space, and the same
// atlas with one x1 cut's copies shifted by one texel along the arc fails (exit 2).
TEST_F(VerifyCli, BakedSpotAtlasVerifiesAndAShiftedCutFails) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_spot").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const CliResult baked = run("bake '" + std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj' --maps ao --samples 8 -o '" +
                              dir + "/D'");
  ASSERT_EQ(baked.exitCode, 0) << baked.output;
  const CliResult ok = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/atlas.json' --maps '" + dir +
                           "/D' -o '" + dir + "/V' --no-images");
  std::printf("spot: exit %d: %s", ok.exitCode, ok.output.c_str());
  ASSERT_EQ(ok.exitCode, 0) << ok.output;
  std::ifstream in(dir + "/V/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  printKinds(report);
  EXPECT_TRUE(report["passed"].get<bool>());
  EXPECT_GT(report["texture_space"]["x1"]["edges"].get<int>(), 0);
  EXPECT_EQ(report["texture_space"]["x1"]["max"], 0.0);
  EXPECT_GT(report["kinds"]["x1"]["cameras"].get<int>(), 0);
  EXPECT_TRUE(report["maps"]["ao.png"]["passed"].get<bool>());
  EXPECT_EQ(report["maps"]["ao.png"]["x1"]["max"], 0.0);

  // Must-fail: the first x1 cut with at least 4 copies gets side b shifted by one along the arc.
  nlohmann::json atlas;
  ASSERT_TRUE(writeShiftedX1Cut(dir, &atlas));
  const CliResult bad = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/shifted.json' -o '" + dir +
                            "/W' --no-images");
  std::printf("spot shifted: exit %d: %s", bad.exitCode, bad.output.c_str());
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
}

// The default scene at MIP level 2, bake-all's default (issue 7): verify passes with every x1
// frame judged chart by chart (render::judgeCharts) at levels 0..2, and fails (exit 2) when one x1
// cut's copies are shifted by one texel along the arc: in texture space and in the rendered band,
// at level 2 too (spot: x1_0 at 32 px per texel, level 2, band p99 0.118 against 0.093 when measured).
TEST_F(VerifyCli, SpotAtMipLevelTwoVerifiesAndAShiftedCutFailsAtLevelTwo) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_spot_l2").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const CliResult baked = run("bake '" + std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj' --mip-level 2 --maps analytic -o '" +
                              dir + "/D'");
  ASSERT_EQ(baked.exitCode, 0) << baked.output;
  const CliResult ok = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/atlas.json' -o '" + dir + "/V' --no-images");
  std::printf("spot l = 2: exit %d: %s", ok.exitCode, ok.output.c_str());
  ASSERT_EQ(ok.exitCode, 0) << ok.output;
  std::ifstream in(dir + "/V/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  printKinds(report);
  EXPECT_EQ(report["mip_level"], 2);
  EXPECT_EQ(report["texture_space"]["x1"]["max"], 0.0);
  EXPECT_EQ(report["kinds"]["x1"]["failed_frames"], 0);
  EXPECT_GT(report["kinds"]["x1"]["chart_reference_charts"].get<int>(), 0);
  int levelTwo = 0;
  for (const nlohmann::json& camera : report["cameras"])
    for (const nlohmann::json& frame : camera["frames"])
      if (camera["kind"] == "x1" && frame["level"] == 2) {
        ++levelTwo;
        EXPECT_TRUE(frame["invisible"].get<bool>()) << frame["name"];
        EXPECT_FALSE(frame["charts"].empty()) << frame["name"];
      }
  EXPECT_GT(levelTwo, 0);
  // T-node cameras of invisible cuts are gated at l = 2 too, their band outside the node's
  // footprint (cmd_verify.cpp, BandOptions::corners): judged at 32 px per texel, level 0, where
  // the view reaches 4 texels from the node; the frames whose whole band lies in the footprint
  // (at 256 and 1024 px per texel the view is within a texel of the node) are counted apart.
  const nlohmann::json& tNode = report["kinds"]["t_node"];
  EXPECT_TRUE(tNode["gated"].get<bool>());
  EXPECT_EQ(tNode["failed_frames"], 0);
  EXPECT_GT(tNode["band_corner_pixels"].get<int>(), 0);
  EXPECT_GT(tNode["corner_frames"].get<int>(), 0);
  int judgedNodeFrames = 0;
  for (const nlohmann::json& camera : report["cameras"])
    for (const nlohmann::json& frame : camera["frames"])
      if (camera["kind"] == "t_node" && camera["gated"].get<bool>() && frame["band"]["count"].get<int>() > 0) {
        ++judgedNodeFrames;
        EXPECT_EQ(frame["pixels_per_texel"], 32) << frame["name"];
        EXPECT_GT(frame["band_corner"].get<int>(), 0) << frame["name"];
        EXPECT_TRUE(frame["invisible"].get<bool>()) << frame["name"];
        EXPECT_FALSE(frame["charts"].empty()) << frame["name"];
      }
  EXPECT_GT(judgedNodeFrames, 0);

  // Must-fail: the first x1 cut with at least 4 copies gets side b shifted by one along the arc.
  nlohmann::json atlas;
  ASSERT_TRUE(writeShiftedX1Cut(dir, &atlas));
  ASSERT_EQ(atlas["mip_level"], 2);
  const CliResult bad = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/shifted.json' -o '" + dir +
                            "/W' --no-images");
  std::printf("spot l = 2 shifted: exit %d: %s", bad.exitCode, bad.output.c_str());
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  std::ifstream badIn(dir + "/W/report.json");
  const nlohmann::json badReport = nlohmann::json::parse(badIn);
  EXPECT_FALSE(badReport["texture_space"]["x1"]["passed"].get<bool>());
  EXPECT_GT(badReport["kinds"]["x1"]["failed_frames"].get<int>(), 0);
  int failedAtTwo = 0;
  for (const nlohmann::json& camera : badReport["cameras"])
    for (const nlohmann::json& frame : camera["frames"])
      if (camera["kind"] == "x1" && frame["level"] == 2 && !frame["invisible"].get<bool>()) ++failedAtTwo;
  EXPECT_GT(failedAtTwo, 0) << "the rendered band at level 2";
}

// A real atlas at MIP level 2 (atlas_bake.h "Padding at the continued point"): qf_bunny_5k at
// 512 x 512, whose x1 cuts are sheared and scaled differently on their two sides. bake + verify
// pass at levels 0..2; the same atlas without its pads (padding as plain copies, what the bake
// wrote before) must fail: a smooth bias in the band at level 0 (x1_0 at 32 pixels per texel:
// band p99 0.0104 against interior 0.0052 + 1/255 when measured), while the texture-space check
// still passes (copies are continuous, only inaccurate).
TEST_F(VerifyCli, BunnyAtMipLevelTwoVerifiesAndFailsWithoutPads) {
  const std::filesystem::path mesh = std::filesystem::path(RA_SHARED_DIR) / "corpus" / "qf_bunny_5k.obj";
  if (!std::filesystem::exists(mesh)) GTEST_SKIP() << "no corpus mesh " << mesh;
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_bunny_l2").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const CliResult baked = run("bake '" + mesh.string() + "' --mip-level 2 --texels 262144 --maps analytic -o '" + dir + "/D'");
  ASSERT_EQ(baked.exitCode, 0) << baked.output;
  std::ifstream atlasIn(dir + "/D/atlas.json");
  nlohmann::json atlas = nlohmann::json::parse(atlasIn);
  ASSERT_EQ(atlas["mip_level"], 2);
  size_t pads = 0;
  for (nlohmann::json& cut : atlas["cuts"])
    if (cut.contains("pads")) {
      EXPECT_EQ(cut["kind"], "x1");
      EXPECT_EQ(cut["pads"].size() % 4, 0u) << "whole units of 4^(l-1) = 4";
      pads += cut["pads"].size();
      cut.erase("pads");
    }
  EXPECT_GT(pads, 1000u);
  const CliResult ok = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/atlas.json' --maps '" + dir +
                           "/D' -o '" + dir + "/V' --no-images");
  std::printf("bunny l = 2: exit %d: %s", ok.exitCode, ok.output.c_str());
  ASSERT_EQ(ok.exitCode, 0) << ok.output;
  std::ifstream in(dir + "/V/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  printKinds(report);
  EXPECT_TRUE(report["passed"].get<bool>());
  EXPECT_EQ(report["mip_level"], 2);
  EXPECT_EQ(report["texture_space"]["x1"]["max"], 0.0);
  EXPECT_TRUE(report["maps"]["analytic.png"]["passed"].get<bool>());
  EXPECT_GT(report["kinds"]["x1"]["cameras"].get<int>(), 0);
  EXPECT_EQ(report["kinds"]["x1"]["failed_frames"], 0);

  // Must-fail: the same atlas with its padding as plain copies.
  std::ofstream(dir + "/D/copies.json") << atlas.dump() << "\n";
  const CliResult bad = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/copies.json' -o '" + dir +
                            "/W' --no-images");
  std::printf("bunny l = 2 without pads: exit %d: %s", bad.exitCode, bad.output.c_str());
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  std::ifstream badIn(dir + "/W/report.json");
  const nlohmann::json badReport = nlohmann::json::parse(badIn);
  EXPECT_EQ(badReport["texture_space"]["x1"]["max"], 0.0) << "copies are continuous, only biased";
  EXPECT_GT(badReport["kinds"]["x1"]["failed_frames"].get<int>(), 0);
}

// A class-D mesh with edges of three and four faces (osd_catmark_nonman_edges): the seam check
// pairs two triangles per edge, so the seams to the others have no kind; a T-node on such an edge
// is not gated as a node of invisible cuts only (vertex 205 of this atlas, where a fin's chart
// meets an x1 cut, failed as one: band p99 0.0104 against interior 0.0056 + 1/255), while the x1
// cameras still judge the cuts themselves; verify passes.
TEST_F(VerifyCli, NodeOnNonManifoldEdgeIsNotGatedAsInvisible) {
  const std::filesystem::path mesh = std::filesystem::path(RA_SHARED_DIR) / "corpus" / "osd_catmark_nonman_edges.obj";
  if (!std::filesystem::exists(mesh)) GTEST_SKIP() << "no corpus mesh " << mesh;
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_nonman").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const CliResult baked = run("bake '" + mesh.string() + "' --maps ao --samples 8 --texels 65536 -o '" + dir + "/D'");
  ASSERT_EQ(baked.exitCode, 0) << baked.output;
  const CliResult r = run("verify '" + dir + "/D/mesh.obj' --atlas '" + dir + "/D/atlas.json' -o '" + dir + "/V' --no-images");
  std::printf("nonman: exit %d: %s", r.exitCode, r.output.c_str());
  EXPECT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(dir + "/V/report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  printKinds(report);
  // Welded edges of mesh.obj with three or more triangles, and their vertices (first of each position).
  std::vector<glm::dvec3> positions;
  std::map<std::array<double, 3>, uint32_t> weldOf;
  std::vector<uint32_t> weld;
  std::map<std::pair<uint32_t, uint32_t>, int> faces;
  std::ifstream obj(dir + "/D/mesh.obj");
  for (std::string line; std::getline(obj, line);) {
    std::istringstream l(line);
    std::string tag;
    l >> tag;
    if (tag == "v") {
      std::array<double, 3> p{};
      l >> p[0] >> p[1] >> p[2];
      weld.push_back(weldOf.emplace(p, uint32_t(weld.size())).first->second);
    } else if (tag == "f") {
      std::vector<uint32_t> c;
      for (std::string corner; l >> corner;) c.push_back(weld[std::stoul(corner) - 1]);
      for (size_t k = 0; k < c.size(); ++k) ++faces[std::minmax(c[k], c[(k + 1) % c.size()])];
    }
  }
  std::set<uint32_t> onNonManifold;
  for (const auto& [e, n] : faces)
    if (n >= 3) onNonManifold.insert(e.first), onNonManifold.insert(e.second);
  ASSERT_FALSE(onNonManifold.empty());
  int nodesOnNonManifold = 0;
  for (const nlohmann::json& camera : report["cameras"]) {
    if (camera["kind"] != "t_node" || !onNonManifold.count(camera["where"]["vertex"].get<uint32_t>())) continue;
    ++nodesOnNonManifold;
    EXPECT_FALSE(camera["gated"].get<bool>()) << camera["name"];
  }
  EXPECT_GT(nodesOnNonManifold, 0);
  EXPECT_GT(report["kinds"]["x1"]["frames_with_band"].get<int>(), 0);
  EXPECT_EQ(report["kinds"]["x1"]["failed_frames"], 0);
}

// `rectatlas render --pass layout`: two unit quads with their own UV rectangles (two charts) seen
// straight down: each chart one colour, the cut between them (the middle column) dark; a quad
// split into two faces with shared UVs stays one chart.
TEST_F(VerifyCli, RenderLayoutPassColoursChartsAndDrawsCuts) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_layout").string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/two.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                                     "vt 0 0\nvt 0.5 0\nvt 0.5 1\nvt 0 1\nvt 0.6 0\nvt 1 0\nvt 1 1\nvt 0.6 1\n"
                                     "f 1/1 2/2 3/3 4/4\nf 2/5 5/6 6/7 3/8\n";
  const std::string out = dir + "/layout.png";
  const CliResult r = run("render '" + dir + "/two.obj' --pass layout --camera 1,0.5,3,1,0.5,0,0,1,0,40 --size 64x64 -o '" +
                          out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const HostImage image = readImageFile(out);
  const glm::vec4 left = image.at(20, 32), right = image.at(44, 32);
  EXPECT_NE(left, right);
  EXPECT_EQ(image.at(24, 32), left);
  int dark = 0;
  for (uint32_t x = 28; x < 36; ++x) dark += image.at(x, 32).x < 0.1f ? 1 : 0;
  EXPECT_EQ(dark, 2) << "one dark pixel on each side of the cut";
  // The same two quads sharing their UVs along x = 1: one chart, no cut.
  std::ofstream(dir + "/one.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                                     "vt 0 0\nvt 0.5 0\nvt 0.5 1\nvt 0 1\nvt 1 0\nvt 1 1\n"
                                     "f 1/1 2/2 3/3 4/4\nf 2/2 5/5 6/6 3/3\n";
  ASSERT_EQ(run("render '" + dir + "/one.obj' --pass layout --camera 1,0.5,3,1,0.5,0,0,1,0,40 --size 64x64 -o '" + out +
                "'").exitCode, 0);
  const HostImage one = readImageFile(out);
  EXPECT_EQ(one.at(20, 32), one.at(44, 32));
  for (uint32_t x = 28; x < 36; ++x) EXPECT_GT(one.at(x, 32).x, 0.1f) << x;
}

TEST_F(VerifyCli, BadInputExitsOne) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_verify_bad").string();
  std::filesystem::create_directories(dir);
  writeCube(dir, {});
  std::ofstream(dir + "/broken.json") << "{\"format\": \"rectatlas-atlas\", \"version\": 1, \"width\": 4}";
  EXPECT_EQ(run("verify '" + dir + "/cube.obj' --atlas '" + dir + "/broken.json' -o '" + dir + "/out'").exitCode, 1);
  EXPECT_EQ(run("verify '" + dir + "/missing.obj' -o '" + dir + "/out'").exitCode, 1);
}

}  // namespace
}  // namespace rectatlas::render::test
