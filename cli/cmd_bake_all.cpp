// `rectatlas bake-all IN [--high HIGH] [--transfer-from OLD] -o DIR` (issue 7): the whole job on
// one model — atlas + bake (`bake`), seam verification (`verify`), glTF export (`export`), two
// renders for people (`render`: the layout coloured by patch and the baked ambient occlusion) —
// and DIR/report.json + DIR/report.html. `--batch LIST_OR_DIR` runs many models into DIR/<name>/,
// `--jobs N` at once, `--shard i/n` only every n-th model starting at i (of the sorted list, so
// any scheduler can spread a library over machines; a model's output depends only on its input
// and the options), and writes DIR/summary.csv, DIR/report.json and DIR/report.html.
//
// Every stage runs as a child process of this executable (cli/subprocess.h) with its own log in
// DIR/logs/: one model's crash never stops a batch, and the stages keep their own contracts.
// Folder: DIR/model.glb, DIR/bake/ (mesh.obj, atlas.json, atlas.png, ao.png, normal.png,
// report.json), DIR/verify/ (renders, heat maps, report.json), DIR/render_layout.png,
// DIR/render_ao.png, DIR/report.json, DIR/report.html, DIR/logs/.
//
// Exit code: 0 when every stage succeeded and verification passed, 2 when verification failed
// (the other stages still run), 1 on bad input or a failed stage. A batch returns the worst of
// its models (1 over 2 over 0).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/commands.h"
#include "cli/report_page.h"
#include "cli/subprocess.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::cli {

namespace {

namespace fs = std::filesystem;

struct BakeAllOptions {
  std::string input;
  std::string high;
  std::string transferFrom;
  std::string outDir;
  std::string batch;         // a list file (one path per line) or a folder of meshes
  uint32_t jobs = 1;
  std::string shard;         // "i/n"
  double texels = 0;         // 0: from the mesh size (defaultTexels)
  // MIP level 2 (issue 7): cuts stay invisible down to level 2. verify judges the band chart by
  // chart against interiors that reach its texel phase (render::judgeCharts): at l >= 1 a level-0
  // cut runs along texel edges, where the bilinear error peaks.
  uint32_t mipLevel = 2;
  uint32_t samples = 64;
  std::string layout = "gmcg";
  double ratioSelection = -1;  // --ratio-selection, passed to bake when given (< 0: bake's default)
  bool verbose = false;
};

struct Shard {
  uint32_t index = 0, count = 1;
};

Shard parseShard(const std::string& text) {
  Shard s;
  if (text.empty()) return s;
  unsigned i = 0, n = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%u%c%u%c", &i, &slash, &n, &extra) != 3 || slash != '/' || n == 0 || i >= n)
    throw core::InvalidInput("bake-all: --shard must be i/n with 0 <= i < n, got '" + text + "'");
  s.index = i, s.count = n;
  return s;
}

// The texel budget for a mesh of `faces` faces: 256 texels per face (a 16 x 16 square each),
// rounded up to a power of four (a square power-of-two atlas), within [2^16, 2^20] — at most a
// 1024 x 1024 atlas, which bakes 64 AO samples in well under a minute on two cores.
double defaultTexels(uint32_t faces) {
  double texels = 1 << 16;
  while (texels < 256.0 * faces && texels < double(1 << 20)) texels *= 4;
  return texels;
}

// The first value of `key` in j or in one of its object members (depth-first, two levels).
const nlohmann::json* findKey(const nlohmann::json& j, const std::string& key, int depth = 2) {
  if (!j.is_object()) return nullptr;
  if (auto it = j.find(key); it != j.end()) return &*it;
  if (depth == 0) return nullptr;
  for (const auto& item : j.items())
    if (const nlohmann::json* found = findKey(item.value(), key, depth - 1)) return found;
  return nullptr;
}

nlohmann::json readJsonFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json();
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json();
  }
}

// The figures a person compares across models (paper Table 1, DESIGN.md "Figures every report
// carries"), taken from the stage reports where they exist.
nlohmann::json figuresOf(const nlohmann::json& bake, const nlohmann::json& verify) {
  nlohmann::json f = nlohmann::json::object();
  const auto copy = [&](const nlohmann::json& from, const std::string& key, const std::string& as) {
    if (const nlohmann::json* v = findKey(from, key)) f[as] = *v;
  };
  copy(bake, "faces", "faces");
  copy(bake, "singularities", "singularities");
  copy(bake, "singularity_reduction", "singularity_reduction");
  if (const nlohmann::json* regions = findKey(bake, "fenced_regions"); regions && regions->is_object())
    for (const char* kind : {"regular", "irregular", "degenerate"})
      if (regions->contains(kind)) f[std::string("fenced_regions_") + kind] = (*regions)[kind];
  copy(bake, "patches", "patches");
  copy(bake, "mcg_patches", "mcg_patches");
  copy(bake, "visible_cut_ratio", "visible_cut_ratio");
  copy(bake, "R10", "R10");
  copy(bake, "R90", "R90");
  copy(bake, "mips_mean", "mips_mean");
  copy(bake, "flipped", "flipped");
  if (const nlohmann::json* atlas = findKey(bake, "atlas"); atlas && atlas->is_object()) {
    if (atlas->contains("width") && atlas->contains("height"))
      f["atlas"] = std::to_string((*atlas)["width"].get<uint64_t>()) + " x " +
                   std::to_string((*atlas)["height"].get<uint64_t>());
    if (atlas->contains("utilization")) f["utilization"] = (*atlas)["utilization"];
  }
  copy(bake, "mip_level", "mip_level");
  copy(bake, "rays_per_second", "rays_per_second");
  copy(verify, "passed", "verify_passed");
  return f;
}

struct ModelJob {
  std::string input;
  fs::path dir;
  uint32_t number = 0, total = 1;  // for progress lines
};

std::mutex gProgressMutex;

void progress(const BakeAllOptions& o, const ModelJob& job, const std::string& what) {
  if (!o.verbose && !isatty(fileno(stderr))) return;
  std::lock_guard<std::mutex> lock(gProgressMutex);
  if (job.total > 1)
    std::fprintf(stderr, "[%u/%u] %s: %s\n", job.number, job.total, fs::path(job.input).filename().c_str(), what.c_str());
  else
    std::fprintf(stderr, "bake-all: %s\n", what.c_str());
}

// Runs the stages of one model; never throws. Returns its report (also written to DIR).
nlohmann::json runModel(const BakeAllOptions& o, const ModelJob& job) {
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json report;
  report["input"] = job.input;
  report["steps"] = nlohmann::json::array();
  report["figures"] = nlohmann::json::object();
  int exitCode = 0;
  std::string problem;
  try {
    fs::create_directories(job.dir / "logs");
    double texels = o.texels;
    if (texels <= 0) texels = defaultTexels(core::readMesh(job.input).faceCount());
    report["options"] = {{"texels", texels}, {"mip_level", o.mipLevel}, {"samples", o.samples},
                         {"layout", o.layout}, {"high", o.high}, {"transfer_from", o.transferFrom}};
    const std::string self = selfExecutable();
    const fs::path bakeDir = job.dir / "bake", verifyDir = job.dir / "verify";
    const auto stage = [&](const std::string& name, const std::vector<std::string>& args) {
      progress(o, job, name);
      const std::string log = "logs/" + name + ".log";
      const ChildRun run = runChild(self, args, (job.dir / log).string());
      report["steps"].push_back({{"name", name}, {"exit_code", run.exitCode}, {"seconds", run.seconds}, {"log", log}});
      return run.exitCode;
    };

    std::vector<std::string> bakeArgs = {"bake", job.input, "--maps", "ao,normal", "--samples", std::to_string(o.samples),
                                         "--mip-level", std::to_string(o.mipLevel), "--texels",
                                         std::to_string(uint64_t(texels)), "--layout", o.layout, "-o", bakeDir.string()};
    if (o.ratioSelection >= 0) bakeArgs.insert(bakeArgs.end(), {"--ratio-selection", std::to_string(o.ratioSelection)});
    if (!o.high.empty()) bakeArgs.insert(bakeArgs.end(), {"--high", o.high});
    if (!o.transferFrom.empty()) bakeArgs.insert(bakeArgs.end(), {"--transfer-from", o.transferFrom});
    if (const int code = stage("bake", bakeArgs); code != 0) {
      exitCode = 1;
      problem = "bake exited with " + std::to_string(code) + " (see logs/bake.log)";
    }
    if (exitCode == 0) {
      const int code = stage("verify", {"verify", (bakeDir / "mesh.obj").string(), "--atlas", (bakeDir / "atlas.json").string(),
                                        "--maps", bakeDir.string(), "-o", verifyDir.string()});
      if (code == kExitCheckFailed) {
        exitCode = 2;
        problem = "verification failed: an invisible cut is visible (see verify/report.json)";
      } else if (code != 0) {
        exitCode = 1;
        problem = "verify exited with " + std::to_string(code) + " (see logs/verify.log)";
      }
    }
    if (exitCode != 1) {
      if (const int code = stage("export", {"export", bakeDir.string(), "-o", (job.dir / "model.glb").string()}); code != 0) {
        exitCode = 1;
        problem = "export exited with " + std::to_string(code) + " (see logs/export.log)";
      }
    }
    if (exitCode != 1) {
      const int layoutCode = stage("render_layout", {"render", (bakeDir / "mesh.obj").string(), "--pass", "layout",
                                                     "--size", "512x512", "-o", (job.dir / "render_layout.png").string()});
      const int aoCode = stage("render_ao", {"render", (bakeDir / "mesh.obj").string(), "--texture",
                                             (bakeDir / "ao.png").string(), "--size", "512x512", "-o",
                                             (job.dir / "render_ao.png").string()});
      if (layoutCode != 0 || aoCode != 0) {
        exitCode = 1;
        problem = "a render failed (see logs/render_layout.log, logs/render_ao.log)";
      }
    }
    const nlohmann::json bakeReport = readJsonFile(bakeDir / "report.json");
    const nlohmann::json verifyReport = readJsonFile(verifyDir / "report.json");
    report["figures"] = figuresOf(bakeReport, verifyReport);
    report["bake"] = bakeReport;
    report["verify"] = verifyReport;
  } catch (const std::exception& e) {  // unreadable input, a folder that cannot be made
    exitCode = 1;
    problem = e.what();
  }
  report["exit_code"] = exitCode;
  report["passed"] = exitCode == 0;
  if (!problem.empty()) report["problem"] = problem;
  report["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The page: whatever images the stages left.
  std::vector<PageImage> images;
  const auto addImage = [&](const std::string& path, const std::string& caption) {
    if (fs::exists(job.dir / path)) images.push_back({path, caption});
  };
  addImage("bake/atlas.png", "the atlas: one colour per patch rectangle");
  addImage("render_layout.png", "the layout: patches coloured");
  addImage("render_ao.png", "the baked ambient occlusion");
  addImage("bake/ao.png", "ambient occlusion map");
  addImage("bake/normal.png", "tangent-space normal map");
  addImage("bake/basecolor.png", "transferred base colour");
  std::error_code error;
  std::vector<std::string> heat;
  for (const auto& entry : fs::directory_iterator(job.dir / "verify", error))
    if (entry.path().extension() == ".png" && entry.path().filename().string().find("heat") != std::string::npos)
      heat.push_back("verify/" + entry.path().filename().string());
  std::sort(heat.begin(), heat.end());
  for (const std::string& h : heat) addImage(h, "verification heat map " + fs::path(h).stem().string());

  std::ofstream(job.dir / "report.json") << report.dump(1) << "\n";
  std::ofstream(job.dir / "report.html") << modelReportPage(report, images);
  progress(o, job, exitCode == 0 ? "passed" : "exit " + std::to_string(exitCode) + ": " + problem);
  return report;
}

// The models of a batch: a folder's mesh files, or a list file's lines (relative to the list).
std::vector<std::string> batchInputs(const std::string& batch) {
  std::vector<std::string> inputs;
  const fs::path path(batch);
  if (fs::is_directory(path)) {
    for (const auto& entry : fs::directory_iterator(path)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      if (entry.is_regular_file() && (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb"))
        inputs.push_back(entry.path().string());
    }
  } else {
    std::ifstream in(path);
    if (!in) throw core::IoError(batch + ": cannot read the batch list (a file of mesh paths or a folder)");
    std::string line;
    while (std::getline(in, line)) {
      const size_t a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
      if (a == std::string::npos || line[a] == '#') continue;
      fs::path item = line.substr(a, b - a + 1);
      if (item.is_relative()) item = path.parent_path() / item;
      inputs.push_back(item.string());
    }
  }
  std::sort(inputs.begin(), inputs.end());
  if (inputs.empty()) throw core::InvalidInput(batch + ": the batch has no mesh (.obj, .ply, .gltf, .glb)");
  return inputs;
}

int worst(int a, int b) {
  if (a == 1 || b == 1) return 1;
  return std::max(a, b);
}

void writeSummaryCsv(const fs::path& path, const std::vector<nlohmann::json>& rows) {
  std::vector<std::string> columns;
  for (const nlohmann::json& row : rows)
    for (const auto& item : row["figures"].items())
      if (std::find(columns.begin(), columns.end(), item.key()) == columns.end()) columns.push_back(item.key());
  std::ofstream csv(path);
  csv << "model,folder,exit_code,seconds";
  for (const std::string& c : columns) csv << "," << c;
  csv << "\n";
  for (const nlohmann::json& row : rows) {
    csv << '"' << row.value("input", std::string()) << "\"," << row.value("folder", std::string()) << ","
        << row.value("exit_code", -1) << "," << row.value("seconds", 0.0);
    for (const std::string& c : columns) {
      csv << ",";
      if (row["figures"].contains(c)) {
        const nlohmann::json& v = row["figures"][c];
        csv << (v.is_string() ? "\"" + v.get<std::string>() + "\"" : v.dump());
      }
    }
    csv << "\n";
  }
  if (!csv) throw core::IoError(path.string() + ": cannot write the summary");
}

int runBatch(const BakeAllOptions& o) {
  const Shard shard = parseShard(o.shard);
  const std::vector<std::string> all = batchInputs(o.batch);
  // Folder names from the whole sorted list (stable whatever the shard): the file's stem, made
  // unique with -2, -3, ... in list order.
  std::map<std::string, int> seen;
  std::vector<ModelJob> jobs;
  for (size_t k = 0; k < all.size(); ++k) {
    std::string name = fs::path(all[k]).stem().string();
    if (const int n = ++seen[name]; n > 1) name += "-" + std::to_string(n);
    if (k % shard.count == shard.index) jobs.push_back({all[k], fs::path(o.outDir) / name, 0, 0});
  }
  for (size_t k = 0; k < jobs.size(); ++k) jobs[k].number = uint32_t(k + 1), jobs[k].total = uint32_t(jobs.size());
  fs::create_directories(o.outDir);

  std::vector<nlohmann::json> rows(jobs.size());
  std::atomic<size_t> next{0};
  const auto worker = [&] {
    for (size_t k; (k = next.fetch_add(1)) < jobs.size();) {
      rows[k] = runModel(o, jobs[k]);
      rows[k]["folder"] = jobs[k].dir.filename().string();
    }
  };
  std::vector<std::thread> threads;
  for (uint32_t t = 0; t < std::min<size_t>(o.jobs, jobs.size()); ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();

  int exitCode = 0;
  uint32_t passed = 0;
  nlohmann::json summary = nlohmann::json::array();
  for (const nlohmann::json& row : rows) {
    exitCode = worst(exitCode, row.value("exit_code", 1));
    passed += row.value("exit_code", 1) == 0;
    summary.push_back({{"input", row["input"]}, {"folder", row["folder"]}, {"exit_code", row["exit_code"]},
                       {"seconds", row["seconds"]}, {"figures", row["figures"]}});
  }
  const fs::path dir(o.outDir);
  writeSummaryCsv(dir / "summary.csv", rows);
  std::ofstream(dir / "report.json")
      << nlohmann::json{{"models", summary}, {"passed", passed}, {"failed", rows.size() - passed},
                        {"shard", o.shard.empty() ? "0/1" : o.shard}, {"exit_code", exitCode}}
             .dump(1)
      << "\n";
  std::ofstream(dir / "report.html") << batchReportPage(summary);
  std::printf("bake-all: %u of %zu models passed; %s\n", passed, rows.size(), (dir / "summary.csv").c_str());
  return exitCode;
}

int runBakeAll(const BakeAllOptions& o) {
  if (o.input.empty() == o.batch.empty())
    throw core::InvalidInput("bake-all: give one model IN or --batch LIST_OR_DIR (not both)");
  if (o.jobs == 0 || o.jobs > 64) throw core::InvalidInput("bake-all: --jobs must be 1..64");
  if (!o.shard.empty() && o.batch.empty()) throw core::InvalidInput("bake-all: --shard needs --batch");
  parseShard(o.shard);
  if (o.layout != "gmcg" && o.layout != "mcg") throw core::InvalidInput("bake-all: --layout must be gmcg or mcg");
  if (o.mipLevel > 6) throw core::InvalidInput("bake-all: --mip-level must be 0..6");
  if (o.samples == 0) throw core::InvalidInput("bake-all: --samples must be at least 1");
  if (o.texels < 0) throw core::InvalidInput("bake-all: --texels must be positive");
  for (const std::string* path : {&o.high, &o.transferFrom})
    if (!path->empty() && !fs::exists(*path)) throw core::IoError(*path + ": no such file");
  if (!o.batch.empty()) return runBatch(o);
  if (!fs::exists(o.input)) throw core::IoError(o.input + ": no such file");
  const nlohmann::json report = runModel(o, {o.input, fs::path(o.outDir), 1, 1});
  std::printf("bake-all: %s; %s\n", report["passed"].get<bool>() ? "passed" : report.value("problem", std::string("failed")).c_str(),
              (fs::path(o.outDir) / "report.html").c_str());
  return report["exit_code"].get<int>();
}

}  // namespace

Command addBakeAllCommand(CLI::App& app) {
  auto options = std::make_shared<BakeAllOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bake-all",
      "The whole job: atlas + bake (AO, normals, optional texture transfer) + seam verification +\n"
      "glTF export + renders, into one folder with report.json and report.html.\n"
      "Exit code 0 when everything passed, 2 when verification failed, 1 on bad input.\n"
      "Batches: --batch LIST_OR_DIR runs every model into DIR/<name>/ and writes DIR/summary.csv.");
  cmd->add_option("input", options->input, "the quad-dominant model (.obj, .ply, .gltf, .glb)");
  cmd->add_option("--high", options->high, "high-resolution mesh: normal-map source and AO occluders");
  cmd->add_option("--transfer-from", options->transferFrom, "textured OBJ whose base colour is resampled into the atlas");
  cmd->add_option("-o,--output", options->outDir, "output folder")->required();
  cmd->add_option("--batch", options->batch, "a file listing mesh paths (one per line) or a folder of meshes");
  cmd->add_option("--jobs", options->jobs, "models run at once in a batch (default 1)");
  cmd->add_option("--shard", options->shard, "i/n: only the models k of the sorted batch with k mod n = i");
  cmd->add_option("--texels", options->texels, "texel budget N_T (default: 256 per face, 2^16..2^20)");
  cmd->add_option("--mip-level", options->mipLevel,
                  "cuts stay invisible down to MIP level l (default 2)");
  cmd->add_option("--samples", options->samples, "AO rays per texel (default 64)");
  cmd->add_option("--layout", options->layout, "layout mode: gmcg (default) or mcg");
  cmd->add_option("--ratio-selection", options->ratioSelection,
                  "the atlas' section 4.4 ratio selection bound R, 0 turns it off (default: off at MIP "
                  "level 1 or more, 2 at level 0; rectatlas atlas --help)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("-v,--verbose", options->verbose, "print each stage to stderr even when it is not a terminal");
  return {cmd, [options] { return runBakeAll(*options); }};
}

}  // namespace rectatlas::cli
