// Benchmark: building rectatlas's HalfedgeMesh against OpenMesh's PolyMesh on every corpus mesh,
// in the same process (OpenMesh gets the faces without repeated vertices). Prints build time (best of 3), the ratio, and how many faces each keeps:
// OpenMesh refuses faces at non-manifold edges ("complex edge"), rectatlas splits locally.
// Usage: bench_mesh [CORPUS_DIR]   (default ../shared/corpus)
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"

#include "bench_timing.h"

namespace {

using rectatlas::bench::bestOf3;
using OmMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace rectatlas::core;
  const fs::path dir = argc > 1 ? fs::path(argv[1]) : fs::path(RA_SHARED_DIR) / "corpus";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".obj" || e.path().extension() == ".ply") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::freopen("/dev/null", "w", stderr);  // OpenMesh prints one line per refused face

  std::printf("%-38s %8s %10s %10s %7s %9s %9s %8s\n", "mesh", "faces", "ours ms", "OM ms",
              "OM/ours", "ours kept", "OM kept", "splits");
  double sumOurs = 0, sumOm = 0;
  for (const fs::path& file : files) {
    const PolygonSoup soup = readMesh(file.string());
    MeshBuildReport report;
    uint32_t oursKept = 0;
    const double tOurs = bestOf3([&] {
      const HalfedgeMesh m = HalfedgeMesh::build(soup, &report);
      oursKept = m.faceCount();
    });
    uint32_t omKept = 0;
    const double tOm = bestOf3([&] {
      OmMesh om;
      om.reserve(soup.vertexCount(), soup.corners.size(), soup.faceCount());
      std::vector<OmMesh::VertexHandle> vh(soup.vertexCount());
      for (uint32_t v = 0; v < soup.vertexCount(); ++v) {
        const Vec3d& p = soup.positions[v];
        vh[v] = om.add_vertex(OmMesh::Point(float(p.x), float(p.y), float(p.z)));
      }
      std::vector<OmMesh::VertexHandle> face;
      omKept = 0;
      for (uint32_t f = 0; f < soup.faceCount(); ++f) {
        face.clear();
        for (uint32_t c = soup.faceStart[f]; c < soup.faceStart[f + 1]; ++c)
          face.push_back(vh[soup.corners[c]]);
        // OpenMesh cannot hold a face that repeats a vertex (it aborts): count it as refused.
        std::vector<OmMesh::VertexHandle> sorted = face;
        std::sort(sorted.begin(), sorted.end());
        if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) continue;
        omKept += om.add_face(face).is_valid();
      }
    });
    sumOurs += tOurs, sumOm += tOm;
    std::printf("%-38s %8u %10.2f %10.2f %7.2f %9u %9u %8u\n", file.filename().c_str(),
                soup.faceCount(), tOurs * 1e3, tOm * 1e3, tOm / tOurs, oursKept, omKept,
                report.splitVertices + report.openedEdgeSides);
  }
  std::printf("total: ours %.1f ms, OpenMesh %.1f ms, ratio OpenMesh/ours %.2f\n", sumOurs * 1e3,
              sumOm * 1e3, sumOm / sumOurs);
  return 0;
}
