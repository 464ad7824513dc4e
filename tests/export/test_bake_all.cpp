// `rectatlas bake-all`: the whole job on the bundled default scene leaves a folder with a
// validator-clean glTF asset, the baked maps, the verification report and a page whose every
// image loads in headless Chromium; batches keep going past a bad model and shards partition the
// list; bad options exit 1 before any work.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "../command_run.h"

namespace {

namespace fs = std::filesystem;

using rectatlas::test::CommandRun;
using rectatlas::test::run;

std::string cli() { return std::string(RA_CLI); }
using rectatlas::test::shellQuoted;

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// bake-all runs verify and render, whose lavapipe driver JIT-compiles pipelines with LLVM and
// frees some small objects only at unload, after LeakSanitizer's exit scan (tests/render/
// CMakeLists.txt). Under the sanitizer build those children would abort on that report, so leak
// detection is off for the children of this test; ASan and UBSan stay on. No effect elsewhere.
[[maybe_unused]] const bool kChildLeakChecksOff = [] { return setenv("ASAN_OPTIONS", "detect_leaks=0:abort_on_error=1", 1) == 0; }();

// One folder per process: engineers and CI jobs share /tmp, and two runs of this test at once
// removed each other's folder (BakeAll.DefaultSceneGivesTheWholeFolder failed once that way).
fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir;
}

// What the page's own script counted after loading it in headless Chromium: {images, broken};
// {-1, -1} when Chromium is not installed.
std::pair<int, int> imagesLoadedInChromium(const fs::path& page) {
  if (run("command -v chromium").exitCode != 0) return {-1, -1};
  const CommandRun dom = run("chromium --headless --no-sandbox --disable-gpu --allow-file-access-from-files "
                             "--virtual-time-budget=5000 --dump-dom 'file://" + fs::absolute(page).string() + "'");
  std::smatch m;
  const std::regex counted("id=\"image-check\">images=([0-9]+) broken=([0-9]+)<");
  if (!std::regex_search(dom.out, m, counted)) return {-2, -2};
  return {std::stoi(m[1]), std::stoi(m[2])};
}

TEST(BakeAll, DefaultSceneGivesTheWholeFolder) {
  const fs::path dir = freshDir("ra_bake_all_spot");
  const std::string scene = std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj";
  const CommandRun job = run(cli() + " bake-all '" + scene + "' --samples 8 --texels 65536 -o " + shellQuoted(dir));
  ASSERT_EQ(job.exitCode, 0) << job.out;

  for (const char* file : {"model.glb", "report.json", "report.html", "render_layout.png", "render_ao.png",
                           "bake/mesh.obj", "bake/atlas.json", "bake/ao.png", "bake/normal.png", "bake/atlas.png",
                           "verify/report.json", "logs/bake.log"})
    EXPECT_TRUE(fs::exists(dir / file)) << file;

  const nlohmann::json report = readJson(dir / "report.json");
  EXPECT_TRUE(report.at("passed").get<bool>());
  EXPECT_EQ(report.at("exit_code").get<int>(), 0);
  // The figures are the stages' own: the layout's patch count as `rectatlas layout` gives it.
  const CommandRun layout = run(cli() + " layout '" + scene + "'");
  ASSERT_EQ(layout.exitCode, 0) << layout.out;
  const nlohmann::json layoutReport = nlohmann::json::parse(layout.out);
  const nlohmann::json& figures = report.at("figures");
  EXPECT_EQ(figures.at("patches"), layoutReport.at("patches"));
  EXPECT_EQ(figures.at("mcg_patches"), layoutReport.at("mcg_patches"));
  EXPECT_EQ(figures.at("flipped").get<int>(), 0);
  EXPECT_TRUE(figures.at("verify_passed").get<bool>());
  EXPECT_EQ(report.at("options").at("mip_level").get<int>(), 2) << "issue 7: MIP level 2 by default";
  EXPECT_EQ(readJson(dir / "bake/atlas.json").at("mip_level").get<int>(), 2);
  EXPECT_EQ(readJson(dir / "verify/report.json").at("mip_level").get<int>(), 2);
  ASSERT_EQ(report.at("steps").size(), 5u);
  for (const nlohmann::json& step : report.at("steps")) EXPECT_EQ(step.at("exit_code").get<int>(), 0) << step.dump();

  const CommandRun validation = run("node '" + std::string(RA_SOURCE_DIR) + "/tests/js/validate_gltf.mjs' " +
                                    shellQuoted(dir / "model.glb"));
  EXPECT_EQ(validation.exitCode, 0) << validation.out;

  const auto [images, broken] = imagesLoadedInChromium(dir / "report.html");
  if (images == -1) GTEST_SKIP() << "chromium is not installed (scripts/setup.sh installs it): page not checked";
  EXPECT_GE(images, 6);
  EXPECT_EQ(broken, 0);
}

// The page check itself must fail on a page with a missing image.
TEST(BakeAll, ChromiumCheckSeesABrokenImage) {
  const fs::path dir = freshDir("ra_bake_all_page");
  fs::create_directories(dir);
  fs::copy_file(fs::path(RA_SOURCE_DIR) / "tests/data" / "ao_4x4.png", dir / "ok.png");
  std::ofstream(dir / "page.html")
      << "<html><body><img src=\"ok.png\"><img src=\"missing.png\"><pre id=\"image-check\">images=? broken=?</pre>"
         "<script>window.addEventListener('load',function(){var i=Array.prototype.slice.call(document.images);"
         "document.getElementById('image-check').textContent='images='+i.length+' broken='+"
         "i.filter(function(x){return !(x.complete&&x.naturalWidth>0)}).length;});</script></body></html>";
  const auto [images, broken] = imagesLoadedInChromium(dir / "page.html");
  if (images == -1) GTEST_SKIP() << "chromium is not installed (scripts/setup.sh installs it)";
  EXPECT_EQ(images, 2);
  EXPECT_EQ(broken, 1);
}

TEST(BakeAll, BadOptionsExitOneBeforeAnyWork) {
  const fs::path dir = freshDir("ra_bake_all_bad");
  const std::string scene = std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj";
  const std::string s = shellQuoted(scene);
  const std::vector<std::string> cases = {"/nonexistent/model.obj", s + " --batch " + s, s + " --shard 1/2",
                                          "--batch " + s + " --shard 2/2", s + " --jobs 0", s + " --layout xyz"};
  for (const std::string& args : cases) {
    const CommandRun r = run(cli() + " bake-all " + args + " -o " + shellQuoted(dir));
    EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("rectatlas:"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "report.json"));
}

// Three unreadable models: every one is tried and reported (one failure never stops the rest),
// and the shards 0/2 and 1/2 split the sorted list between them.
TEST(BakeAll, BatchKeepsGoingAndShardsPartition) {
  const fs::path in = freshDir("ra_bake_all_batch_in");
  fs::create_directories(in);
  for (const char* name : {"a.obj", "b.obj", "c.obj"}) std::ofstream(in / name) << "v 0 0 0\nf 1 2 3\n";
  const fs::path all = freshDir("ra_bake_all_batch");
  const CommandRun r = run(cli() + " bake-all --batch " + shellQuoted(in) + " --jobs 2 -o " + shellQuoted(all));
  EXPECT_EQ(r.exitCode, 1) << r.out;
  const nlohmann::json summary = readJson(all / "report.json");
  ASSERT_EQ(summary.at("models").size(), 3u);
  EXPECT_EQ(summary.at("failed").get<int>(), 3);
  for (const char* name : {"a", "b", "c"}) {
    EXPECT_TRUE(fs::exists(all / name / "report.json")) << name;
    EXPECT_EQ(readJson(all / name / "report.json").at("exit_code").get<int>(), 1);
  }
  std::ifstream csv(all / "summary.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 4);  // header + one row per model

  const fs::path shard0 = freshDir("ra_bake_all_shard0"), shard1 = freshDir("ra_bake_all_shard1");
  run(cli() + " bake-all --batch " + shellQuoted(in) + " --shard 0/2 -o " + shellQuoted(shard0));
  run(cli() + " bake-all --batch " + shellQuoted(in) + " --shard 1/2 -o " + shellQuoted(shard1));
  EXPECT_TRUE(fs::exists(shard0 / "a") && fs::exists(shard0 / "c") && !fs::exists(shard0 / "b"));
  EXPECT_TRUE(fs::exists(shard1 / "b") && !fs::exists(shard1 / "a") && !fs::exists(shard1 / "c"));
}

}  // namespace
