// bench_io: read time of every corpus mesh through readMesh, and our OBJ reader against
// tinyobjloader (double precision, polygons kept) on the same file in the same process.
//
//   bench_io [CORPUS_DIR] [REPEATS]   (default: RA_SHARED_DIR/corpus, 5 repeats; best time kept)
//
// Times include reading the file from disk (page cache warm after the first repeat), as a
// caller of readMesh sees them.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/io.h"

namespace {

using Clock = std::chrono::steady_clock;

template <typename Fn>
double bestSeconds(int repeats, Fn&& fn) {
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    auto start = Clock::now();
    fn();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
  }
  return best;
}

size_t tinyobjFaces(const std::string& path) {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn;
  std::string err;
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, path.c_str(), nullptr,
                        /*triangulate=*/false))
    return 0;
  size_t faces = 0;
  for (const tinyobj::shape_t& s : shapes) faces += s.mesh.num_face_vertices.size();
  return faces;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = argc > 1 ? argv[1] : std::string(RA_SHARED_DIR) + "/corpus";
  int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::string ext = entry.path().extension().string();
    if (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::printf("%-40s %9s %10s %12s %10s %7s\n", "file", "faces", "seconds", "faces/s", "tinyobj s",
              "ratio");
  double oursObj = 0, theirsObj = 0;
  std::string largest;
  size_t largestFaces = 0;
  double largestSeconds = 0;
  int failures = 0;
  for (const auto& file : files) {
    std::string path = file.string();
    size_t faces = 0;
    double seconds = 0;
    try {
      seconds = bestSeconds(repeats, [&] { faces = rectatlas::core::readMesh(path).faceCount(); });
    } catch (const std::exception& e) {
      std::printf("%-40s FAILED: %s\n", file.filename().c_str(), e.what());
      ++failures;
      continue;
    }
    std::printf("%-40s %9zu %10.4f %12.0f", file.filename().c_str(), faces, seconds, faces / seconds);
    if (file.extension() == ".obj") {
      size_t theirFaces = 0;
      double theirs = bestSeconds(repeats, [&] { theirFaces = tinyobjFaces(path); });
      std::printf(" %10.4f %6.2fx%s", theirs, theirs / seconds,
                  theirFaces == faces ? "" : "  (face counts differ!)");
      oursObj += seconds;
      theirsObj += theirs;
    }
    std::printf("\n");
    if (faces > largestFaces) {
      largestFaces = faces;
      largest = file.filename().string();
      largestSeconds = seconds;
    }
  }
  if (oursObj > 0)
    std::printf("all OBJ files: ours %.4f s, tinyobjloader %.4f s, tinyobjloader/ours = %.2fx\n",
                oursObj, theirsObj, theirsObj / oursObj);
  if (!largest.empty())
    std::printf("most faces: %s, %zu faces in %.4f s\n", largest.c_str(), largestFaces,
                largestSeconds);

  // The largest meshes again as OBJ (written by writeObj, 9 significant digits): what the OBJ
  // reader does on a file of that size, against tinyobjloader.
  for (const char* name : {"vox_armadillo_225k.ply", "fg_cg57_hd_86k.ply"}) {
    std::filesystem::path ply = std::filesystem::path(dir) / name;
    if (!std::filesystem::exists(ply)) continue;
    std::string obj = (std::filesystem::temp_directory_path() /
                       (std::string("bench_io_") + name + ".obj")).string();
    rectatlas::core::writeObj(rectatlas::core::readMesh(ply.string()), obj);
    size_t faces = 0;
    double ours = bestSeconds(repeats, [&] { faces = rectatlas::core::readObj(obj).faceCount(); });
    double theirs = bestSeconds(repeats, [&] { tinyobjFaces(obj); });
    std::printf("%s as OBJ (%.1f MB): %zu faces in %.4f s (%.0f faces/s), tinyobjloader %.4f s, "
                "ratio %.2fx\n",
                name, std::filesystem::file_size(obj) / 1e6, faces, ours, faces / ours, theirs,
                theirs / ours);
    std::filesystem::remove(obj);
  }
  return failures == 0 ? 0 : 1;
}
