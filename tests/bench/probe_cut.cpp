// probe_cut: the texel values and the CPU bilinear lookup error on both sides of one seam edge of
// a baked atlas (DESIGN.md "Verification of seam invisibility"; paper §5, Fig. 13), for telling a
// real discontinuity of the bake from an artefact of verify's rendered band. It bakes the analytic
// signal exactly as `rectatlas verify` does (cli::bakeAnalytic, 8-bit codes with the relations
// re-applied, the box-filtered chain of bake::mipChain8) and, on lines parallel to the edge at
// inward distances e (level-0 texels) on each side, compares bake::sampleBilinearCode with the
// signal at the surface point: mean / p99 / max of max over R, G, B of |lookup - f| per level.
// Then it lists the x1 pads of the edge's cut whose texels lie beside the edge (codes, floats and
// the signal at the continued points).
// Usage: probe_cut MESH.obj ATLAS.json V0 V1 [--pads] (bake-all's bake/mesh.obj and atlas.json; V0 V1
// a seam edge, as verify's report.json names it under "where"). Environment: PROBE_PROFILE=E (and
// PROBE_LEVEL=J) prints the error along the line at distance E on level J; PROBE_CHANNEL=C lists
// channel C in the pads; PROBE_IDEAL=1 sets every pad texel to the signal at its own continued
// point before quantization (the accuracy the two sides could have without the relation).
// Not a benchmark: a diagnostic, built with the benchmarks, run on demand.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli/cmd_verify.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/io.h"
#include "rectatlas/render/analytic.h"

using namespace rectatlas;

namespace {

struct Located {
  uint32_t triangle = bake::kNoTriangle;
  glm::dvec3 bary{0.0};
};

Located locate(const bake::BakeAtlas& atlas, const std::vector<uint32_t>& tris, glm::dvec2 q) {
  Located best;
  double bestDepth = -1e-6;
  for (uint32_t t : tris) {
    const glm::dvec2 a(atlas.cornerUvs[3 * t]), b(atlas.cornerUvs[3 * t + 1]), c(atlas.cornerUvs[3 * t + 2]);
    const double d = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(d) < 1e-12) continue;
    const double l1 = ((q.x - a.x) * (c.y - a.y) - (q.y - a.y) * (c.x - a.x)) / d;
    const double l2 = ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)) / d;
    const double l0 = 1 - l1 - l2;
    const double depth = std::min({l0, l1, l2});
    if (depth > bestDepth) bestDepth = depth, best = {t, {l0, l1, l2}};
  }
  return best;
}

double percentile99(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(std::ceil(0.99 * double(v.size()))) - 1)];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: probe_cut MESH.obj ATLAS.json V0 V1 [--pads]\n");
    return 1;
  }
  const bool listPads = argc > 5 && std::string(argv[5]) == "--pads";
  const core::PolygonSoup soup = core::readMesh(argv[1]);
  const bake::AtlasDescription description = bake::readAtlasJson(argv[2]).description;
  const bake::BakeAtlas atlas = bake::atlasFromSoup(soup, description);
  const uint32_t v0 = uint32_t(std::atoi(argv[3])), v1 = uint32_t(std::atoi(argv[4]));
  const bake::TexelSamples samples = bake::computeTexelSamples(atlas);
  const glm::vec3 wave = cli::analyticWave(atlas, 24.0f);
  bake::Image baked = cli::bakeAnalytic(atlas, samples, wave);
  // PROBE_IDEAL: every pad texel set to the signal at its own continued point (no continuity).
  if (std::getenv("PROBE_IDEAL"))
    for (size_t p = 0; p < samples.pads.size(); ++p)
      for (int side = 0; side < 2; ++side) {
        if (samples.padTriangle[2 * p + side] == bake::kNoTriangle) continue;
        const glm::vec4 f = render::analyticSignal(samples.padPosition[2 * p + side], wave);
        float* t = baked.texel(side == 0 ? samples.pads[p].padA : samples.pads[p].padB);
        t[0] = f.x, t[1] = f.y, t[2] = f.z;
      }
  const std::vector<uint16_t> codes16 = bake::quantize(baked, 255, &samples);
  bake::StoredTexels stored{atlas.width, atlas.height, 3, {}};
  for (uint16_t c : codes16) stored.codes.push_back(uint8_t(std::min<uint16_t>(c, 255)));
  const uint32_t l = atlas.mipLevel;
  const std::vector<bake::StoredTexels> chain = bake::mipChain8(stored, l + 1);
  const std::vector<bake::SeamEdge> edges = bake::findSeamEdges(atlas);
  const bake::SeamEdge* edge = nullptr;
  for (const bake::SeamEdge& e : edges)
    if (std::min(e.v0, e.v1) == std::min(v0, v1) && std::max(e.v0, e.v1) == std::max(v0, v1)) edge = &e;
  if (!edge) {
    std::fprintf(stderr, "no seam edge %u %u\n", v0, v1);
    return 1;
  }
  for (const bake::SeamEdge& e : edges)
    for (uint32_t v : {edge->v0, edge->v1})
      if (e.v0 == v || e.v1 == v)
        std::printf("seam edge at %u: %u-%u kind %d cut %d patches %u/%u texels %.2f/%.2f\n", v, e.v0, e.v1, int(e.kind), e.cut,
                    atlas.trianglePatch[e.triangleA], atlas.trianglePatch[e.triangleB], e.texelsA, e.texelsB);
  const glm::vec3 nA = glm::normalize(glm::cross(atlas.positions[atlas.triangles[edge->triangleA][1]] - atlas.positions[atlas.triangles[edge->triangleA][0]],
                                                 atlas.positions[atlas.triangles[edge->triangleA][2]] - atlas.positions[atlas.triangles[edge->triangleA][0]]));
  const glm::vec3 nB = glm::normalize(glm::cross(atlas.positions[atlas.triangles[edge->triangleB][1]] - atlas.positions[atlas.triangles[edge->triangleB][0]],
                                                 atlas.positions[atlas.triangles[edge->triangleB][2]] - atlas.positions[atlas.triangles[edge->triangleB][0]]));
  std::printf("atlas %u x %u l=%u; edge %u-%u cut %d kind %d tri %u/%u patch %u/%u length %.4f texels %.3f/%.3f"
              " normals cos %.3f\n",
              atlas.width, atlas.height, l, edge->v0, edge->v1, edge->cut, int(edge->kind), edge->triangleA,
              edge->triangleB, atlas.trianglePatch[edge->triangleA], atlas.trianglePatch[edge->triangleB],
              edge->length3d, edge->texelsA, edge->texelsB, glm::dot(nA, nB));
  std::printf("uvA %.3f,%.3f -> %.3f,%.3f   uvB %.3f,%.3f -> %.3f,%.3f\n", edge->uvA0.x, edge->uvA0.y, edge->uvA1.x,
              edge->uvA1.y, edge->uvB0.x, edge->uvB0.y, edge->uvB1.x, edge->uvB1.y);

  const double offsets[] = {0.0, 0.0625, 0.125, 0.25, 0.375, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0};
  for (int side = 0; side < 2; ++side) {
    const uint32_t T = side == 0 ? edge->triangleA : edge->triangleB;
    const uint32_t patch = atlas.trianglePatch[T];
    std::vector<uint32_t> tris;
    for (uint32_t t = 0; t < atlas.triangleCount(); ++t)
      if (atlas.trianglePatch[t] == patch) tris.push_back(t);
    const glm::dvec2 a(side == 0 ? edge->uvA0 : edge->uvB0), b(side == 0 ? edge->uvA1 : edge->uvB1);
    glm::dvec2 n(-(b - a).y, (b - a).x);
    n = glm::normalize(n);
    glm::dvec2 third(0.0);
    for (int k = 0; k < 3; ++k) third += glm::dvec2(atlas.cornerUvs[3 * T + k]) / 3.0;
    if (glm::dot(third - a, n) < 0) n = -n;
    std::printf("side %c (patch %u): inward (%.3f, %.3f)\n", side == 0 ? 'A' : 'B', patch, n.x, n.y);
    std::printf("   e(texels)  level: mean p99 max (codes)   | float level-0 lookup mean max\n");
    for (double e : offsets) {
      std::printf("   %6.4f ", e);
      for (uint32_t j = 0; j <= l; ++j) {
        std::vector<double> err;
        for (int i = 1; i < 400; ++i) {
          const double s = i / 400.0;
          const glm::dvec2 q = a + s * (b - a) + e * n;
          const Located at = locate(atlas, tris, q);
          if (at.triangle == bake::kNoTriangle) continue;
          const std::array<uint32_t, 3>& v = atlas.triangles[at.triangle];
          const glm::vec3 P = glm::vec3(at.bary.x * glm::dvec3(atlas.positions[v[0]]) + at.bary.y * glm::dvec3(atlas.positions[v[1]]) +
                                        at.bary.z * glm::dvec3(atlas.positions[v[2]]));
          const glm::vec4 f = render::analyticSignal(P, wave);
          double worst = 0;
          for (uint32_t c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(bake::sampleBilinearCode(chain[j], atlas.width, atlas.height, q, c, 8) -
                                             255.0 * double(f[int(c)])));
          err.push_back(worst);
        }
        if (std::getenv("PROBE_PROFILE") && e == std::atof(std::getenv("PROBE_PROFILE")) && j == uint32_t(std::getenv("PROBE_LEVEL") ? std::atoi(std::getenv("PROBE_LEVEL")) : 0)) {
          std::printf("\n   profile:");
          for (size_t i = 0; i < err.size(); i += 8) std::printf(" %.1f", err[i]);
          std::printf("\n          ");
        }
        double mean = 0, mx = 0;
        for (double x : err) mean += x, mx = std::max(mx, x);
        mean /= std::max<size_t>(1, err.size());
        std::printf("| L%u %5.2f %5.2f %5.2f ", j, mean, percentile99(err), mx);
      }
      std::printf("\n");
    }
  }
  if (const char* at = std::getenv("PROBE_AT")) {  // "x,y": every triangle holding the UV point
    glm::dvec2 q(0.0);
    std::sscanf(at, "%lf,%lf", &q.x, &q.y);
    for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
      const glm::dvec2 a(atlas.cornerUvs[3 * t]), b(atlas.cornerUvs[3 * t + 1]), c(atlas.cornerUvs[3 * t + 2]);
      const double d = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
      if (std::abs(d) < 1e-12) continue;
      const double l1 = ((q.x - a.x) * (c.y - a.y) - (q.y - a.y) * (c.x - a.x)) / d;
      const double l2 = ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)) / d;
      if (std::min({1 - l1 - l2, l1, l2}) < -1e-4) continue;
      const std::array<uint32_t, 3>& v = atlas.triangles[t];
      std::printf("at (%.3f, %.3f): triangle %u patch %u signed UV area %.4f corners (%.3f,%.3f) (%.3f,%.3f) (%.3f,%.3f) verts %u %u %u\n", q.x, q.y, t,
                  atlas.trianglePatch[t], d / 2, a.x, a.y, b.x, b.y, c.x, c.y, v[0], v[1], v[2]);
    }
  }
  if (std::getenv("PROBE_TEXELS")) {
    // Covered texels within 2.5 texels of either side's segment: role, source and the value
    // against the signal at the texel's own sample point (copies of another 3D point show here).
    for (int side = 0; side < 2; ++side) {
      const glm::dvec2 a(side == 0 ? edge->uvA0 : edge->uvB0), b(side == 0 ? edge->uvA1 : edge->uvB1);
      const glm::dvec2 lo = glm::min(a, b) - 2.5, hi = glm::max(a, b) + 2.5;
      for (int y = int(std::ceil(lo.y)); y <= int(std::floor(hi.y)); ++y)
        for (int x = int(std::ceil(lo.x)); x <= int(std::floor(hi.x)); ++x) {
          if (x < 0 || y < 0 || x >= int(atlas.width) || y >= int(atlas.height)) continue;
          const uint32_t t = uint32_t(y) * atlas.width + uint32_t(x);
          if (samples.triangle[t] == bake::kNoTriangle) continue;
          const glm::vec4 f = render::analyticSignal(samples.position[t], wave);
          double err = 0;
          for (int c = 0; c < 3; ++c) err = std::max(err, std::abs(double(stored.codes[size_t(t) * 3 + size_t(c)]) - 255.0 * f[c]));
          std::printf("texel %c (%d,%d) patch %u role %d source (%u,%u) code-f %.2f\n", side == 0 ? 'A' : 'B', x, y,
                      atlas.trianglePatch[samples.triangle[t]], int(samples.role[t]), samples.source[t] % atlas.width,
                      samples.source[t] / atlas.width, err);
        }
    }
  }
  if (!listPads || edge->cut < 0) return 0;
  // Pads of the cut beside the edge: inA within 3 texels of side A's segment.
  const bake::Cut& cut = atlas.cuts[size_t(edge->cut)];
  const glm::dvec2 a(edge->uvA0), b(edge->uvA1);
  size_t first = 0;
  for (int32_t c = 0; c < edge->cut; ++c) first += atlas.cuts[size_t(c)].pads.size();
  const auto at = [&](uint32_t t) { return glm::dvec2(t % atlas.width, t / atlas.width); };
  std::printf("pads of cut %d: %zu (first %zu); channel 0: code padA inB | padB inA | floats | f(a*) f(b*)\n", edge->cut,
              cut.pads.size(), first);
  for (size_t p = 0; p < cut.pads.size(); ++p) {
    const bake::TexelPad& pad = cut.pads[p];
    const glm::dvec2 q = at(pad.inA);
    const double s = glm::dot(q - a, b - a) / glm::dot(b - a, b - a);
    const double dist = std::abs((q - a).x * (b - a).y - (q - a).y * (b - a).x) / glm::length(b - a);
    if (s < -0.05 || s > 1.05 || dist > 3) continue;
    const size_t g = first + p;
    glm::vec4 fa(-1), fb(-1);
    if (samples.padTriangle[2 * g] != bake::kNoTriangle) fa = render::analyticSignal(samples.padPosition[2 * g], wave);
    if (samples.padTriangle[2 * g + 1] != bake::kNoTriangle) fb = render::analyticSignal(samples.padPosition[2 * g + 1], wave);
    const int ch = std::getenv("PROBE_CHANNEL") ? std::atoi(std::getenv("PROBE_CHANNEL")) : 0;
    const auto code = [&](uint32_t t) { return int(stored.codes[size_t(t) * 3 + size_t(ch)]); };
    const auto flt = [&](uint32_t t) { return 255.0f * baked.texel(t)[ch]; };
    std::printf("  s %.3f d %.2f inA (%g,%g) padA (%g,%g) | codes %3d %3d | %3d %3d | %7.2f %7.2f | %7.2f %7.2f | %7.2f %7.2f\n",
                s, dist, at(pad.inA).x, at(pad.inA).y, at(pad.padA).x, at(pad.padA).y, code(pad.padA), code(pad.inB),
                code(pad.padB), code(pad.inA), flt(pad.padA), flt(pad.inB), flt(pad.padB), flt(pad.inA), 255.0f * fa[ch],
                255.0f * fb[ch]);
    float ea = 0, eb = 0, ma = 0, mb = 0;
    for (int c = 0; c < 3; ++c) {
      const glm::vec4 ga = samples.padTriangle[2 * g] != bake::kNoTriangle ? render::analyticSignal(samples.padPosition[2 * g], wave) : glm::vec4(0);
      const glm::vec4 gb = samples.padTriangle[2 * g + 1] != bake::kNoTriangle ? render::analyticSignal(samples.padPosition[2 * g + 1], wave) : glm::vec4(0);
      const auto big = [](float x, float y) { return std::abs(x) > std::abs(y) ? x : y; };
      ea = big(ea, 255.0f * (baked.texel(pad.padA)[c] - ga[c])), eb = big(eb, 255.0f * (baked.texel(pad.padB)[c] - gb[c]));
      ma = big(ma, 255.0f * (baked.texel(pad.inB)[c] - ga[c])), mb = big(mb, 255.0f * (baked.texel(pad.inA)[c] - gb[c]));
    }
    std::printf("      all channels: padA - f(a*) %6.2f padB - f(b*) %6.2f | copy mismatch inB - f(a*) %6.2f inA - f(b*) %6.2f\n", ea, eb, ma, mb);
    const float unit = glm::length(samples.position[pad.inA] - samples.position[pad.inB]);
    std::printf("      tri A %u B %u  |a* - P(inB)| %.4f |b* - P(inA)| %.4f (|P(inA) - P(inB)| %.4f)\n",
                samples.padTriangle[2 * g], samples.padTriangle[2 * g + 1],
                glm::length(samples.padPosition[2 * g] - samples.position[pad.inB]),
                glm::length(samples.padPosition[2 * g + 1] - samples.position[pad.inA]), unit);
  }
  return 0;
}
