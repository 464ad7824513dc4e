// HTML report pages of `bake-all` (report_page.h).
#include "cli/report_page.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace rectatlas::cli {

namespace {

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:2em;max-width:1200px;color:#222}"
    "h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.5em}"
    "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}"
    "td.n{text-align:right;font-variant-numeric:tabular-nums}"
    ".ok{color:#070;font-weight:bold}.bad{color:#b00;font-weight:bold}"
    "figure{display:inline-block;margin:0 1em 1em 0;vertical-align:top}"
    "figure img{max-width:360px;max-height:360px;border:1px solid #ccc;image-rendering:pixelated}"
    "figcaption{font-size:.85em;color:#555;max-width:360px}";

// Counts the page's images once everything has loaded (read by tests in headless Chromium).
constexpr const char* kImageCheck =
    "<pre id=\"image-check\">images=? broken=?</pre>\n"
    "<script>window.addEventListener('load',function(){var i=Array.prototype.slice.call("
    "document.images);var b=i.filter(function(x){return !(x.complete&&x.naturalWidth>0)});"
    "document.getElementById('image-check').textContent='images='+i.length+' broken='+b.length;"
    "});</script>\n";

std::string valueText(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
    return buf;
  }
  return v.dump();
}

std::string status(const nlohmann::json& report) {
  const int code = report.value("exit_code", -1);
  if (code == 0) return "<span class=\"ok\">passed</span>";
  if (code == 2) return "<span class=\"bad\">verification failed</span>";
  return "<span class=\"bad\">failed (exit " + std::to_string(code) + ")</span>";
}

}  // namespace

std::string htmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string modelReportPage(const nlohmann::json& report, const std::vector<PageImage>& images) {
  std::ostringstream s;
  const std::string input = report.value("input", std::string("?"));
  s << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>rectatlas: "
    << htmlEscape(input) << "</title><style>" << kStyle << "</style></head><body>\n";
  s << "<h1>rectatlas bake-all: " << htmlEscape(input) << "</h1>\n<p>" << status(report) << "</p>\n";
  if (report.contains("figures") && report["figures"].is_object()) {
    s << "<h2>Figures (paper Table 1 and the atlas)</h2>\n<table>\n";
    for (const auto& [key, value] : report["figures"].items())
      s << "<tr><th>" << htmlEscape(key) << "</th><td class=\"n\">" << htmlEscape(valueText(value))
        << "</td></tr>\n";
    s << "</table>\n";
  }
  if (!images.empty()) {
    s << "<h2>Images</h2>\n";
    for (const PageImage& image : images)
      s << "<figure><a href=\"" << htmlEscape(image.path) << "\"><img src=\"" << htmlEscape(image.path)
        << "\" alt=\"" << htmlEscape(image.caption) << "\"></a><figcaption>" << htmlEscape(image.caption)
        << "</figcaption></figure>\n";
  }
  if (report.contains("steps") && report["steps"].is_array()) {
    s << "<h2>Stages</h2>\n<table>\n<tr><th>stage</th><th>exit code</th><th>seconds</th><th>log</th></tr>\n";
    for (const nlohmann::json& step : report["steps"])
      s << "<tr><td>" << htmlEscape(step.value("name", std::string())) << "</td><td class=\"n\">"
        << step.value("exit_code", -1) << "</td><td class=\"n\">"
        << htmlEscape(valueText(step.value("seconds", nlohmann::json(0.0)))) << "</td><td><a href=\""
        << htmlEscape(step.value("log", std::string())) << "\">" << htmlEscape(step.value("log", std::string()))
        << "</a></td></tr>\n";
    s << "</table>\n";
  }
  s << kImageCheck << "</body></html>\n";
  return s.str();
}

std::string batchReportPage(const std::vector<nlohmann::json>& rows) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>rectatlas batch</title><style>"
    << kStyle << "</style></head><body>\n<h1>rectatlas bake-all batch: " << rows.size() << " models</h1>\n";
  // The union of the figure names, in first-seen order, as columns.
  std::vector<std::string> columns;
  for (const nlohmann::json& row : rows)
    if (row.contains("figures") && row["figures"].is_object())
      for (const auto& item : row["figures"].items())
        if (std::find(columns.begin(), columns.end(), item.key()) == columns.end()) columns.push_back(item.key());
  s << "<table>\n<tr><th>model</th><th>status</th><th>seconds</th>";
  for (const std::string& c : columns) s << "<th>" << htmlEscape(c) << "</th>";
  s << "</tr>\n";
  for (const nlohmann::json& row : rows) {
    const std::string folder = row.value("folder", std::string());
    s << "<tr><td><a href=\"" << htmlEscape(folder) << "/report.html\">"
      << htmlEscape(row.value("input", std::string("?"))) << "</a></td><td>" << status(row)
      << "</td><td class=\"n\">" << htmlEscape(valueText(row.value("seconds", nlohmann::json(0.0)))) << "</td>";
    for (const std::string& c : columns) {
      s << "<td class=\"n\">";
      if (row.contains("figures") && row["figures"].contains(c)) s << htmlEscape(valueText(row["figures"][c]));
      s << "</td>";
    }
    s << "</tr>\n";
  }
  s << "</table>\n" << kImageCheck << "</body></html>\n";
  return s.str();
}

}  // namespace rectatlas::cli
