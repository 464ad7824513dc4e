// The HTML pages `bake-all` writes for people to read: one per model (the atlas image, the layout
// and baked renders, the verification heat maps, the paper's Table 1 figures, the stage timings)
// and one per batch (a row per model, linking each model's page). Pages are self-contained
// except for their images (relative paths); a small inline script records, once the page has
// loaded, how many images it has and how many failed to load, in the element #image-check
// ("images=N broken=K"), which the tests read back from headless Chromium.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rectatlas::cli {

struct PageImage {
  std::string path;     // relative to the page
  std::string caption;
};

// report: what bake-all writes to report.json (keys: input, passed, exit_code, steps, figures).
std::string modelReportPage(const nlohmann::json& report, const std::vector<PageImage>& images);

// rows: one report.json per model (as modelReportPage takes), with "folder" added: the model's
// folder relative to the batch page.
std::string batchReportPage(const std::vector<nlohmann::json>& rows);

// Text with <, >, & and " replaced by entities.
std::string htmlEscape(const std::string& text);

}  // namespace rectatlas::cli
