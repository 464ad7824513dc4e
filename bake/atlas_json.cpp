// The atlas description file: writer, checked reader and the OBJ + JSON loader (atlas_json.h;
// texel_grid.h conventions, paper §5 and Fig. 13).
#include "rectatlas/bake/atlas_json.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::bake {

namespace {

const char* kindName(CutKind kind) {
  switch (kind) {
    case CutKind::kInvisibleX1: return "x1";
    case CutKind::kInvisibleX2: return "x2";
    case CutKind::kVisible: return "visible";
  }
  return "?";
}

[[noreturn]] void bad(const std::string& source, const std::string& what) {
  throw core::InvalidInput(source + ": " + what);
}

// An integer in [lo, hi] at j[key] (where names the element in messages).
uint32_t unsignedAt(const nlohmann::json& j, const char* key, uint64_t lo, uint64_t hi,
                    const std::string& source, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) bad(source, where + " has no \"" + key + "\"");
  const nlohmann::json& v = j.at(key);
  if (!v.is_number_integer()) bad(source, where + " \"" + key + "\" is not an integer");
  const int64_t x = v.get<int64_t>();
  if (x < int64_t(lo) || uint64_t(x) > hi)
    bad(source, where + " \"" + key + "\" = " + std::to_string(x) + " is outside [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return uint32_t(x);
}

// A texel index (array element) below count.
uint32_t texelAt(const nlohmann::json& v, uint32_t count, const std::string& source,
                 const std::string& where) {
  if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() >= int64_t(count))
    bad(source, where + ": " + v.dump() + " is not a texel index below " + std::to_string(count));
  return uint32_t(v.get<int64_t>());
}

}  // namespace

AtlasDescription describeAtlas(const BakeAtlas& atlas) {
  AtlasDescription d;
  d.width = atlas.width;
  d.height = atlas.height;
  d.mipLevel = atlas.mipLevel;
  d.patches = atlas.patches;
  d.cuts = atlas.cuts;
  d.nodes = atlas.nodes;
  d.fiveTurnSites = atlas.fiveTurnSites;
  d.fiveTurnListed = atlas.fiveTurnListed;
  return d;
}

std::string atlasJsonText(const AtlasDescription& d, const std::string& mesh) {
  std::ostringstream s;
  s << "{\n \"format\": \"" << kAtlasFormat << "\",\n \"version\": " << kAtlasFormatVersion
    << ",\n \"mesh\": " << nlohmann::json(mesh).dump() << ",\n \"width\": " << d.width
    << ",\n \"height\": " << d.height << ",\n \"mip_level\": " << d.mipLevel
    << ",\n \"patches\": [";
  for (size_t p = 0; p < d.patches.size(); ++p) {
    const PatchRect& r = d.patches[p];
    s << (p ? ",\n  " : "\n  ") << "{\"x\": " << r.x << ", \"y\": " << r.y << ", \"w\": " << r.w
      << ", \"h\": " << r.h << "}";
  }
  s << (d.patches.empty() ? "],\n" : "\n ],\n") << " \"cuts\": [";
  for (size_t c = 0; c < d.cuts.size(); ++c) {
    const Cut& cut = d.cuts[c];
    nlohmann::json j;
    j["kind"] = kindName(cut.kind);
    j["patch_a"] = cut.patchA;
    j["patch_b"] = cut.patchB;
    nlohmann::json copies = nlohmann::json::array(), midpoints = nlohmann::json::array();
    for (const TexelCopy& copy : cut.copies) copies.push_back({copy.a, copy.b});
    for (const TexelMidpoint& m : cut.midpoints) midpoints.push_back({m.texel, m.a, m.b});
    j["copies"] = std::move(copies);
    j["midpoints"] = std::move(midpoints);
    if (!cut.pads.empty()) {
      nlohmann::json pads = nlohmann::json::array();
      for (const TexelPad& pad : cut.pads) pads.push_back({pad.padA, pad.inB, pad.padB, pad.inA});
      j["pads"] = std::move(pads);
    }
    s << (c ? ",\n  " : "\n  ") << j.dump();
  }
  s << (d.cuts.empty() ? "]" : "\n ]");
  if (!d.nodes.empty()) {
    s << ",\n \"nodes\": [";
    for (size_t k = 0; k < d.nodes.size(); ++k) {
      const NodeRelation& node = d.nodes[k];
      nlohmann::json j;
      j["slots"] = node.slots;
      j["fields"] = node.fields;
      nlohmann::json coefficients = nlohmann::json::array(), texels = nlohmann::json::array();
      for (const int8_t c : node.coefficients) coefficients.push_back(int(c));
      for (const NodeTexel& t : node.texels) texels.push_back({t.texel, t.base, t.from});
      j["coefficients"] = std::move(coefficients);
      j["summed"] = node.summed;
      j["texels"] = std::move(texels);
      s << (k ? ",\n  " : "\n  ") << j.dump();
    }
    s << "\n ]";
  }
  if (d.fiveTurnListed) {
    s << ",\n \"five_turn_nodes\": [";
    for (size_t k = 0; k < d.fiveTurnSites.size(); ++k) {
      const nlohmann::json j = {{"corner", d.fiveTurnSites[k].corner}, {"cuts", d.fiveTurnSites[k].cuts}};
      s << (k ? ",\n  " : "\n  ") << j.dump();
    }
    s << (d.fiveTurnSites.empty() ? "]" : "\n ]");
  }
  s << "\n}\n";
  return s.str();
}

void writeAtlasJson(const AtlasDescription& d, const std::string& mesh, const std::string& path) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw core::IoError(path + ": cannot open for writing");
  f << atlasJsonText(d, mesh);
  if (!f) throw core::IoError(path + ": write failed");
}

AtlasFile parseAtlasJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) bad(source, "not a JSON object");
  if (!j.contains("format") || j["format"] != kAtlasFormat)
    bad(source, std::string("\"format\" is not \"") + kAtlasFormat + "\"");
  const uint32_t version = unsignedAt(j, "version", 0, 1u << 30, source, "the file");
  if (version != kAtlasFormatVersion)
    bad(source, "version " + std::to_string(version) + " is not supported (only " +
                    std::to_string(kAtlasFormatVersion) + ")");
  AtlasFile file;
  if (!j.contains("mesh") || !j["mesh"].is_string() || j["mesh"].get<std::string>().empty())
    bad(source, "\"mesh\" is not a file name");
  file.mesh = j["mesh"].get<std::string>();
  file.meshPath = (std::filesystem::path(source).parent_path() / file.mesh).string();
  AtlasDescription& d = file.description;
  d.width = unsignedAt(j, "width", 1, 32768, source, "the file");
  d.height = unsignedAt(j, "height", 1, 32768, source, "the file");
  d.mipLevel = unsignedAt(j, "mip_level", 0, 15, source, "the file");
  const uint32_t block = 1u << d.mipLevel;
  if (d.width % block || d.height % block)
    bad(source, "the " + std::to_string(d.width) + " x " + std::to_string(d.height) +
                    " image is not a multiple of 2^mip_level = " + std::to_string(block));
  if (!j.contains("patches") || !j["patches"].is_array()) bad(source, "\"patches\" is not an array");
  const nlohmann::json& patches = j["patches"];
  for (size_t p = 0; p < patches.size(); ++p) {
    const std::string where = "patch " + std::to_string(p);
    PatchRect r;
    r.x = unsignedAt(patches[p], "x", 0, d.width - 1, source, where);
    r.y = unsignedAt(patches[p], "y", 0, d.height - 1, source, where);
    r.w = unsignedAt(patches[p], "w", 1, d.width, source, where);
    r.h = unsignedAt(patches[p], "h", 1, d.height, source, where);
    if (uint64_t(r.x) + r.w > d.width || uint64_t(r.y) + r.h > d.height)
      bad(source, where + " {x " + std::to_string(r.x) + ", y " + std::to_string(r.y) + ", w " +
                      std::to_string(r.w) + ", h " + std::to_string(r.h) + "} leaves the " +
                      std::to_string(d.width) + " x " + std::to_string(d.height) + " image");
    d.patches.push_back(r);
  }
  if (!j.contains("cuts") || !j["cuts"].is_array()) bad(source, "\"cuts\" is not an array");
  const nlohmann::json& cuts = j["cuts"];
  const uint32_t texels = d.width * d.height;
  const uint32_t patchCount = static_cast<uint32_t>(d.patches.size());
  const auto inPatch = [&](uint32_t texel, uint32_t p) {
    return d.patches[p].contains(texel % d.width, texel / d.width);
  };
  for (size_t c = 0; c < cuts.size(); ++c) {
    const std::string where = "cut " + std::to_string(c);
    const nlohmann::json& jc = cuts[c];
    if (!jc.is_object() || !jc.contains("kind") || !jc["kind"].is_string())
      bad(source, where + " has no \"kind\"");
    Cut cut;
    const std::string kind = jc["kind"].get<std::string>();
    if (kind == "x1") cut.kind = CutKind::kInvisibleX1;
    else if (kind == "x2") cut.kind = CutKind::kInvisibleX2;
    else if (kind == "visible") cut.kind = CutKind::kVisible;
    else bad(source, where + " kind \"" + kind + "\" is not x1, x2 or visible");
    if (patchCount == 0) bad(source, where + " refers to patches but there are none");
    cut.patchA = unsignedAt(jc, "patch_a", 0, patchCount - 1, source, where);
    cut.patchB = unsignedAt(jc, "patch_b", 0, patchCount - 1, source, where);
    const nlohmann::json empty = nlohmann::json::array();
    const nlohmann::json& copies = jc.contains("copies") ? jc["copies"] : empty;
    const nlohmann::json& midpoints = jc.contains("midpoints") ? jc["midpoints"] : empty;
    if (!copies.is_array() || !midpoints.is_array())
      bad(source, where + " \"copies\" or \"midpoints\" is not an array");
    if (cut.kind == CutKind::kVisible && (!copies.empty() || !midpoints.empty()))
      bad(source, where + " is visible but lists texel relations");
    if (cut.kind == CutKind::kInvisibleX1 && !midpoints.empty())
      bad(source, where + " is x1 but lists midpoints");
    for (size_t k = 0; k < copies.size(); ++k) {
      const std::string w = where + " copy " + std::to_string(k);
      if (!copies[k].is_array() || copies[k].size() != 2) bad(source, w + " is not [a, b]");
      const TexelCopy copy{texelAt(copies[k][0], texels, source, w),
                           texelAt(copies[k][1], texels, source, w)};
      if (!inPatch(copy.a, cut.patchA) || !inPatch(copy.b, cut.patchB))
        bad(source, w + " [" + std::to_string(copy.a) + ", " + std::to_string(copy.b) +
                        "] is not inside patches " + std::to_string(cut.patchA) + " and " +
                        std::to_string(cut.patchB));
      cut.copies.push_back(copy);
    }
    for (size_t k = 0; k < midpoints.size(); ++k) {
      const std::string w = where + " midpoint " + std::to_string(k);
      if (!midpoints[k].is_array() || midpoints[k].size() != 3) bad(source, w + " is not [t, a, b]");
      const TexelMidpoint m{texelAt(midpoints[k][0], texels, source, w),
                            texelAt(midpoints[k][1], texels, source, w),
                            texelAt(midpoints[k][2], texels, source, w)};
      if (!inPatch(m.texel, cut.patchB) || !inPatch(m.a, cut.patchB) || !inPatch(m.b, cut.patchB))
        bad(source, w + " is not inside the fine patch " + std::to_string(cut.patchB));
      cut.midpoints.push_back(m);
    }
    const nlohmann::json& pads = jc.contains("pads") ? jc["pads"] : empty;
    if (!pads.is_array()) bad(source, where + " \"pads\" is not an array");
    const size_t unit = d.mipLevel == 0 ? 0 : size_t(1) << (2 * (d.mipLevel - 1));
    if (!pads.empty() && (cut.kind != CutKind::kInvisibleX1 || unit == 0 || pads.size() % unit != 0))
      bad(source, where + " lists pads but is not a x1 cut at mip_level >= 1 with whole units of 4^(l-1)");
    for (size_t k = 0; k < pads.size(); ++k) {
      const std::string w = where + " pad " + std::to_string(k);
      if (!pads[k].is_array() || pads[k].size() != 4) bad(source, w + " is not [padA, inB, padB, inA]");
      const TexelPad pad{texelAt(pads[k][0], texels, source, w), texelAt(pads[k][1], texels, source, w),
                         texelAt(pads[k][2], texels, source, w), texelAt(pads[k][3], texels, source, w)};
      if (!inPatch(pad.padA, cut.patchA) || !inPatch(pad.inA, cut.patchA) || !inPatch(pad.padB, cut.patchB) ||
          !inPatch(pad.inB, cut.patchB))
        bad(source, w + " is not inside patches " + std::to_string(cut.patchA) + " and " + std::to_string(cut.patchB));
      cut.pads.push_back(pad);
    }
    d.cuts.push_back(std::move(cut));
  }
  if (j.contains("nodes")) {
    const nlohmann::json& nodes = j["nodes"];
    if (!nodes.is_array()) bad(source, "\"nodes\" is not an array");
    const size_t unit = d.mipLevel == 0 ? 0 : size_t(1) << (2 * (d.mipLevel - 1));
    if (!nodes.empty() && unit == 0) bad(source, "\"nodes\" at mip_level 0");
    for (size_t k = 0; k < nodes.size(); ++k) {
      const std::string where = "node " + std::to_string(k);
      const nlohmann::json& jn = nodes[k];
      NodeRelation node;
      node.slots = unsignedAt(jn, "slots", 1, 64, source, where);
      node.fields = unsignedAt(jn, "fields", 1, 64, source, where);
      if (!jn.contains("coefficients") || !jn["coefficients"].is_array() ||
          jn["coefficients"].size() != size_t(node.slots) * node.fields)
        bad(source, where + " \"coefficients\" is not an array of slots x fields integers");
      for (const nlohmann::json& c : jn["coefficients"]) {
        if (!c.is_number_integer() || c.get<int64_t>() < -4 || c.get<int64_t>() > 4)
          bad(source, where + " coefficient " + c.dump() + " is not an integer in -4..4");
        node.coefficients.push_back(int8_t(c.get<int64_t>()));
      }
      if (!jn.contains("summed") || !jn["summed"].is_array() || jn["summed"].size() != node.slots)
        bad(source, where + " \"summed\" is not an array of one 0 or 1 per slot");
      for (const nlohmann::json& x : jn["summed"]) {
        if (!x.is_number_integer() || (x.get<int64_t>() != 0 && x.get<int64_t>() != 1))
          bad(source, where + " \"summed\" entry " + x.dump() + " is not 0 or 1");
        node.summed.push_back(uint8_t(x.get<int64_t>()));
      }
      if (!jn.contains("texels") || !jn["texels"].is_array() || jn["texels"].size() != node.slots * unit)
        bad(source, where + " \"texels\" is not an array of slots x 4^(l-1) entries");
      for (size_t t = 0; t < jn["texels"].size(); ++t) {
        const nlohmann::json& e = jn["texels"][t];
        const std::string w = where + " texel " + std::to_string(t);
        if (!e.is_array() || e.size() != 3) bad(source, w + " is not [texel, base, from]");
        const NodeTexel x{texelAt(e[0], texels, source, w), texelAt(e[1], texels, source, w),
                          texelAt(e[2], texels, source, w)};
        if (x.texel == x.base) bad(source, w + " is its own base");
        node.texels.push_back(x);
      }
      d.nodes.push_back(std::move(node));
    }
  }
  if (j.contains("five_turn_nodes")) {
    const nlohmann::json& sites = j["five_turn_nodes"];
    if (!sites.is_array()) bad(source, "\"five_turn_nodes\" is not an array");
    if (!sites.empty() && d.mipLevel == 0) bad(source, "\"five_turn_nodes\" at mip_level 0");
    d.fiveTurnListed = true;
    for (size_t k = 0; k < sites.size(); ++k) {
      const std::string where = "five-turn node " + std::to_string(k);
      const nlohmann::json& js = sites[k];
      FiveTurnSite site;
      site.corner = unsignedAt(js, "corner", 0, uint32_t(std::max<size_t>(d.patches.size(), 1) - 1), source, where);
      if (!js.contains("cuts") || !js["cuts"].is_array() || js["cuts"].size() != 3)
        bad(source, where + " \"cuts\" is not an array of three cut indices");
      for (size_t c = 0; c < 3; ++c) {
        const nlohmann::json& x = js["cuts"][c];
        if (!x.is_number_unsigned() || x.get<uint64_t>() >= d.cuts.size() || d.cuts[x.get<size_t>()].kind != CutKind::kInvisibleX1)
          bad(source, where + " cut " + x.dump() + " is not the index of a x1 cut");
        site.cuts[c] = x.get<uint32_t>();
      }
      if (!(site.cuts[0] < site.cuts[1] && site.cuts[1] < site.cuts[2])) bad(source, where + " \"cuts\" are not ascending");
      d.fiveTurnSites.push_back(site);
    }
  }
  return file;
}

AtlasFile readAtlasJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::IoError(path + ": cannot open the atlas description");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw core::InvalidInput(path + ": not valid JSON: " + e.what());
  }
  return parseAtlasJson(j, path);
}

BakeAtlas loadAtlas(const std::string& path) {
  const AtlasFile file = readAtlasJson(path);
  const core::PolygonSoup soup = core::readMesh(file.meshPath);
  BakeAtlas atlas = atlasFromSoup(soup, file.description);
  if (const std::string problem = atlas.validate(); !problem.empty())
    throw core::InvalidInput(path + " with " + file.meshPath + ": the atlas is not usable: " + problem);
  return atlas;
}

core::PolygonSoup atlasSoup(const BakeAtlas& atlas) {
  core::PolygonSoup soup;
  soup.source = "mesh.obj";
  for (const glm::vec3& p : atlas.positions) soup.positions.push_back({p.x, p.y, p.z});
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    soup.addFace({atlas.triangles[t][0], atlas.triangles[t][1], atlas.triangles[t][2]});
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = atlas.cornerUvs[3 * t + k];
      const glm::vec3 n = atlas.cornerNormals[3 * t + k];
      soup.cornerTexcoords.push_back(uint32_t(soup.texcoords.size()));
      soup.texcoords.push_back({(double(uv.x) + 0.5) / atlas.width, 1.0 - (double(uv.y) + 0.5) / atlas.height});
      soup.cornerNormals.push_back(uint32_t(soup.normals.size()));
      soup.normals.push_back({n.x, n.y, n.z});
    }
  }
  return soup;
}

}  // namespace rectatlas::bake
