// Mesh statistics: exact figures on small meshes, and `rectatlas stats --json` against the
// independent ../shared/tools/meshstats.py on every corpus mesh.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "mesh_builders.h"
#include "rectatlas/core/mesh_stats.h"
#include "scratch_dir.h"

namespace rectatlas::core {
namespace {

namespace fs = std::filesystem;

std::string sharedDir() {
  const char* env = std::getenv("RA_SHARED");
  return env ? env : RA_SHARED_DIR;
}

// Runs a shell command, returns its standard output and sets *status to its exit status.
std::string run(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int rc = pclose(pipe);
  *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return out;
}

TEST(MeshStats, GridWithBoundary) {
  const MeshStats s = computeMeshStats(test::grid(3, 2));
  EXPECT_EQ(s.vertices, 12u);
  EXPECT_EQ(s.faces, 6u);
  EXPECT_EQ(s.quads, 6u);
  EXPECT_EQ(s.edges, 17u);
  EXPECT_EQ(s.boundaryEdges, 10u);
  EXPECT_EQ(s.boundaryLoops, 1u);
  EXPECT_EQ(s.interiorVertices, 2u);
  EXPECT_EQ(s.irregularInterior, 0u);
  EXPECT_EQ(s.irregularBoundary, 4u);  // the four corners have valence 2
  EXPECT_EQ(s.euler, 1);
  EXPECT_EQ(s.components, 1u);
}

TEST(MeshStats, CubeTorusAndDefects) {
  const MeshStats cube = computeMeshStats(test::subdividedCube(3));
  EXPECT_EQ(cube.irregularInterior, 8u);
  EXPECT_EQ(cube.euler, 2);
  EXPECT_EQ(cube.boundaryLoops, 0u);
  EXPECT_EQ(computeMeshStats(test::torus(6, 5)).euler, 0);

  PolygonSoup s = test::grid(2, 1);
  s.addFace({0, 1, 4, 3});  // duplicate of face 0
  s.addFace({1, 1, 2});     // degenerate and dropped (two distinct vertices)
  s.addFace({0, 3, 0, 2});  // degenerate (repeated vertex) but kept
  s.positions.push_back({9, 9, 9});
  const MeshStats d = computeMeshStats(s);
  EXPECT_EQ(d.duplicateFaces, 1u);
  EXPECT_EQ(d.degenerateFaces, 2u);
  EXPECT_EQ(d.faces, 4u);
  EXPECT_EQ(d.unreferencedVertices, 1u);
  EXPECT_EQ(d.verticesInFile, 7u);
  // Edge (1,4) has faces 0, 1 and the duplicate; edge (0,3) has face 0, the duplicate and
  // face (0,3,0,2) twice.
  EXPECT_EQ(d.nonmanifoldEdges, 2u);
}

TEST(MeshStats, NonManifoldVertexAndComponents) {
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
  s.addFace({0, 1, 2});
  s.addFace({0, 3, 4});
  s.addFace({5, 6, 7});
  const MeshStats m = computeMeshStats(s);
  EXPECT_EQ(m.nonmanifoldVertices, 1u);
  EXPECT_EQ(m.components, 2u);  // the bowtie is one component through its shared vertex
  EXPECT_EQ(m.boundaryLoops, 2u);
  EXPECT_EQ(m.triangles, 3u);
}

TEST(MeshStats, TJunctionsOnAnEdgeLongerThanTheGridReach) {
  // A strip of 600 unit quads whose bottom vertices 1..599 lie on the top edge of one 600 x 1
  // quad. That edge spans 601 cells of the grid (cell = median boundary edge = 1), more than a
  // grid-only search looks at: all 599 junctions are found by the full scan and marked long.
  PolygonSoup s = test::grid(600, 1);
  const uint32_t a = s.vertexCount();
  s.positions.push_back({0, -1, 0});
  s.positions.push_back({600, -1, 0});
  s.addFace({a, a + 1, 600, 0});
  const MeshStats m = computeMeshStats(s);
  EXPECT_EQ(m.tjunctions, 599u);
  EXPECT_EQ(m.tjunctionsOnLongEdges, 599u);
  EXPECT_EQ(computeMeshStats(test::grid(3, 3)).tjunctions, 0u);
}

// Corpus agreement. The corpus files are read from ../shared/corpus (RA_SHARED overrides).
class CorpusStats : public ::testing::TestWithParam<std::string> {};

TEST_P(CorpusStats, AgreesWithMeshstatsPy) {
  const fs::path file = fs::path(sharedDir()) / "corpus" / GetParam();
  ASSERT_TRUE(fs::exists(file)) << file;
  const fs::path tmp = rectatlas::test::scratchPath("ra_meshstats_" + GetParam()).string() + ".json";
  int status = -1;
  const std::string pyOut =
      run("/usr/bin/python3 '" + sharedDir() + "/tools/meshstats.py' '" + file.string() +
              "' --json '" + tmp.string() + "' 2>&1",
          &status);
  ASSERT_EQ(status, 0) << pyOut;
  std::ifstream in(tmp);
  const nlohmann::json py = nlohmann::json::parse(in).begin().value();
  fs::remove(tmp);

  const std::string ourOut = run(std::string("'") + RA_CLI + "' stats --json '" + file.string() + "'", &status);
  ASSERT_EQ(status, 0) << ourOut;
  const nlohmann::json ours = nlohmann::json::parse(ourOut);

  const std::pair<const char*, const char*> keys[] = {
      {"vertices", "V"},
      {"faces", "F"},
      {"quads", "n_quads"},
      {"triangles", "n_tris"},
      {"ngons", "n_ngons"},
      {"irregular_interior", "irregular_interior"},
      {"irregular_boundary", "irregular_boundary"},
      {"boundary_loops", "boundary_loops"},
      {"nonmanifold_edges", "nonmanifold_edges"},
      {"nonmanifold_vertices", "nonmanifold_verts"},
      {"components", "components"},
      {"euler", "euler_char"},
      {"degenerate_faces", "degenerate_faces"},
      {"duplicate_faces", "duplicate_faces"},
      {"edges", "E"},
      {"boundary_edges", "boundary_edges"},
      {"interior_vertices", "interior_verts"},
      {"boundary_vertices", "boundary_verts"},
      {"unreferenced_vertices", "unreferenced_verts"},
      {"vertices_in_file", "V_file"},
      {"inconsistent_edges", "inconsistent_orient_edges"},
      {"max_face_degree", "max_deg"},
  };
  for (const auto& [ourKey, pyKey] : keys)
    EXPECT_EQ(ours.at(ourKey).get<int64_t>(), py.at(pyKey).get<int64_t>())
        << GetParam() << ": " << ourKey << " vs meshstats.py " << pyKey;
  // T-junctions: meshstats.py skips boundary edges whose bounding box spans more than 512 cells of
  // its grid; rectatlas tests those too (tjunctions_on_long_edges counts what only they give), so
  // the tool's figure is ours less that part. Only fg_cg57_hd_86k has any (24 of 446).
  EXPECT_EQ(ours.at("tjunctions").get<int64_t>() - ours.at("tjunctions_on_long_edges").get<int64_t>(),
            py.at("tjunction_verts").get<int64_t>())
      << GetParam() << ": tjunctions";
  // The halfedge mesh keeps every face with three distinct corners.
  EXPECT_TRUE(ours.at("halfedge_mesh").at("valid").get<bool>()) << ours["halfedge_mesh"].dump();
  EXPECT_EQ(ours["halfedge_mesh"]["faces"].get<int64_t>(), ours["faces"].get<int64_t>());
}

std::vector<std::string> corpusFiles() {
  std::vector<std::string> names;
  const fs::path dir = fs::path(sharedDir()) / "corpus";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".obj" || ext == ".ply") names.push_back(e.path().filename().string());
    }
  std::sort(names.begin(), names.end());
  return names;
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Corpus, CorpusStats, ::testing::ValuesIn(corpusFiles()), testName);

}  // namespace
}  // namespace rectatlas::core
