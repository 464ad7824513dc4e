// JSON files the commands write: reports and layout/atlas descriptions, one format (indent 1,
// trailing newline) and one error (IoError naming the path) for all of them.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rectatlas::cli {

// Writes `j` to `path`; throws core::IoError naming the path when it cannot.
void writeJson(const nlohmann::json& j, const std::string& path);

// A command's report: to `path`, or to stdout when `path` is empty.
void emitReport(const nlohmann::json& report, const std::string& path);

}  // namespace rectatlas::cli
