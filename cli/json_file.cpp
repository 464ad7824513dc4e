// JSON output of the commands (see json_file.h).
#include "cli/json_file.h"

#include <cstdio>
#include <fstream>

#include "rectatlas/core/errors.h"

namespace rectatlas::cli {

void writeJson(const nlohmann::json& j, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw core::IoError(path + ": cannot open for writing");
  f << j.dump(1) << '\n';
  if (!f) throw core::IoError(path + ": write failed");
}

void emitReport(const nlohmann::json& report, const std::string& path) {
  if (path.empty())
    std::printf("%s\n", report.dump(1).c_str());
  else
    writeJson(report, path);
}

}  // namespace rectatlas::cli
