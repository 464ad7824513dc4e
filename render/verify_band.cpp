// The band, interior, jump and interior-difference figures of one verification frame, each
// kind's band around its own cuts only (verify_band.h; issue 6 item 4; DESIGN.md "Verification of
// seam invisibility"; paper §4.3, §5).
#include "rectatlas/render/verify_band.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "rectatlas/render/seam_errors.h"

namespace rectatlas::render {

void CutSides::add(uint32_t chart, glm::vec2 a, glm::vec2 b, BandCutKind kind) {
  if (chart >= byChart_.size()) byChart_.resize(size_t(chart) + 1);
  byChart_[chart].push_back({a, b, kind});
}

size_t CutSides::sideCount() const {
  size_t n = 0;
  for (const std::vector<Side>& s : byChart_) n += s.size();
  return n;
}

bool CutSides::nearest(uint32_t chart, glm::vec2 uv, uint32_t preferred, BandCutKind* kind, float* distance) const {
  if (chart >= byChart_.size() || byChart_[chart].empty()) return false;
  // Squared distances; a tie (within a relative 1e-6, the sides' common end) goes to a preferred kind.
  float best = std::numeric_limits<float>::infinity();
  BandCutKind bestKind = BandCutKind::kVisible;
  for (const Side& s : byChart_[chart]) {
    const glm::vec2 ab = s.b - s.a;
    const float len2 = glm::dot(ab, ab);
    const float t = len2 > 0 ? std::clamp(glm::dot(uv - s.a, ab) / len2, 0.0f, 1.0f) : 0.0f;
    const glm::vec2 q = s.a + t * ab - uv;
    const float d2 = glm::dot(q, q);
    const float slack = 1e-6f * d2;
    if (!(best < std::numeric_limits<float>::infinity()) || d2 < best - slack ||
        (d2 <= best + slack && (preferred & bandKindBit(s.kind)) && !(preferred & bandKindBit(bestKind)))) {
      best = std::min(best, d2);
      bestKind = s.kind;
    }
  }
  *kind = bestKind;
  *distance = std::sqrt(best);
  return true;
}

namespace {

// Squared Euclidean distance transform of one row/column (Felzenszwalb and Huttenlocher).
void edt1d(const std::vector<float>& f, std::vector<float>& d, std::vector<int>& v, std::vector<float>& z) {
  const int n = int(f.size());
  constexpr float kInf = std::numeric_limits<float>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf, z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    if (f[q] == kInf) continue;
    if (f[v[0]] == kInf) {
      v[0] = q;
      continue;
    }
    float s = ((f[q] + float(q) * q) - (f[v[k]] + float(v[k]) * v[k])) / (2.0f * (q - v[k]));
    while (k > 0 && s <= z[k]) {
      --k;
      s = ((f[q] + float(q) * q) - (f[v[k]] + float(v[k]) * v[k])) / (2.0f * (q - v[k]));
    }
    ++k;
    v[k] = q, z[k] = s, z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < float(q)) ++k;
    const float dq = float(q - v[k]);
    d[q] = f[v[k]] == kInf ? kInf : dq * dq + f[v[k]];
  }
}

// Euclidean distance from every pixel to the nearest source pixel (+infinity without one).
std::vector<float> distanceToSources(const std::vector<uint8_t>& source, uint32_t w, uint32_t h) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::vector<float> grid(size_t(w) * h, kInf);
  for (size_t i = 0; i < grid.size(); ++i)
    if (source[i]) grid[i] = 0.0f;
  const uint32_t n = std::max(w, h);
  std::vector<float> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  for (uint32_t x = 0; x < w; ++x) {
    f.resize(h), d.resize(h);
    for (uint32_t y = 0; y < h; ++y) f[y] = grid[size_t(y) * w + x];
    edt1d(f, d, v, z);
    for (uint32_t y = 0; y < h; ++y) grid[size_t(y) * w + x] = d[y];
  }
  for (uint32_t y = 0; y < h; ++y) {
    f.resize(w), d.resize(w);
    for (uint32_t x = 0; x < w; ++x) f[x] = grid[size_t(y) * w + x];
    edt1d(f, d, v, z);
    for (uint32_t x = 0; x < w; ++x) grid[size_t(y) * w + x] = std::sqrt(d[x]);
  }
  return grid;
}

// Covered pixels with a covered 4-neighbour of another patch id. The distance to the nearest
// pixel of another id is within one pixel of the distance to these.
std::vector<uint8_t> idCutPixels(const HostImage& patch) {
  const uint32_t w = patch.width, h = patch.height;
  const auto covered = [&](uint32_t x, uint32_t y) { return patch.texels[(size_t(y) * w + x) * 4 + 3] > 0.5f; };
  const auto id = [&](uint32_t x, uint32_t y) { return patch.texels[(size_t(y) * w + x) * 4]; };
  std::vector<uint8_t> cut(size_t(w) * h, 0);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      if (!covered(x, y)) continue;
      cut[size_t(y) * w + x] = (x + 1 < w && covered(x + 1, y) && id(x + 1, y) != id(x, y)) ||
                               (x > 0 && covered(x - 1, y) && id(x - 1, y) != id(x, y)) ||
                               (y + 1 < h && covered(x, y + 1) && id(x, y + 1) != id(x, y)) ||
                               (y > 0 && covered(x, y - 1) && id(x, y - 1) != id(x, y));
    }
  return cut;
}

// Seams inside one chart (a patch glued to itself, such as a strip whose two ends are one x1 cut:
// the chart id does not change across it): 4-adjacent covered pixels of one id whose texture
// positions are more than max(minTexels, 8 x the frame's median step between such neighbours)
// level-0 texels apart. Marks both pixels of each such pair: 2 when both lie within that
// threshold of a cut side of the chart (a seam), else 1 (the chart over itself: a silhouette);
// returns the threshold (0: none).
float uvJumpPixels(const HostImage& patch, const CutSides& sides, float minTexels, std::vector<uint8_t>* marked) {
  const uint32_t w = patch.width, h = patch.height;
  marked->assign(size_t(w) * h, 0);
  const auto covered = [&](size_t i) { return patch.texels[i * 4 + 3] > 0.5f; };
  const auto uv = [&](size_t i) { return sides.texelUv(patch.texels[i * 4 + 1], patch.texels[i * 4 + 2]); };
  std::vector<float> steps;
  const auto forPairs = [&](auto&& visit) {
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const size_t i = size_t(y) * w + x;
        if (!covered(i)) continue;
        for (size_t j : {x + 1 < w ? i + 1 : i, y + 1 < h ? i + w : i})
          if (j != i && covered(j) && patch.texels[i * 4] == patch.texels[j * 4]) visit(i, j, glm::length(uv(i) - uv(j)));
      }
  };
  forPairs([&](size_t, size_t, float step) { steps.push_back(step); });
  if (steps.empty()) return 0.0f;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const float threshold = std::max(minTexels, 8.0f * steps[steps.size() / 2]);
  const auto onSide = [&](size_t i) {
    BandCutKind kind;
    float distance = 0;
    return sides.nearest(uint32_t(patch.texels[i * 4]), uv(i), kAllBandKinds, &kind, &distance) &&
           distance <= threshold;
  };
  forPairs([&](size_t i, size_t j, float step) {
    if (step <= threshold) return;
    const uint8_t mark = onSide(i) && onSide(j) ? 2 : 1;
    (*marked)[i] = std::max((*marked)[i], mark);
    (*marked)[j] = std::max((*marked)[j], mark);
  });
  return threshold;
}

ErrorStats statsOf(std::vector<float> values) {
  ScalarImage image{uint32_t(values.size()), 1, std::move(values)};
  return errorStats(image);
}

// The p99 of values (the rank of errorStats), 0 when empty.
float p99Of(std::vector<float> values) {
  if (values.empty()) return 0.0f;
  const size_t rank = size_t(std::ceil(0.99 * double(values.size())));
  std::nth_element(values.begin(), values.begin() + (rank - 1), values.end());
  return values[rank - 1];
}

// The id of the nearest pixel of another id among `own`'s covered pixels within `radius` of pixel
// (x, y) (ties: the smaller id); its own id without one (a band beside a seam inside its chart).
uint32_t nearestOtherChart(const HostImage& own, uint32_t x, uint32_t y, int radius) {
  const uint32_t w = own.width, h = own.height;
  const float mine = own.texels[(size_t(y) * w + x) * 4];
  int best = std::numeric_limits<int>::max();
  float bestId = mine;
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int64_t qx = int64_t(x) + dx, qy = int64_t(y) + dy;
      if (qx < 0 || qy < 0 || qx >= int64_t(w) || qy >= int64_t(h)) continue;
      const float* q = &own.texels[(size_t(qy) * w + size_t(qx)) * 4];
      if (q[3] <= 0.5f || q[0] == mine) continue;
      const int d2 = dx * dx + dy * dy;
      if (d2 < best || (d2 == best && q[0] < bestId)) best = d2, bestId = q[0];
    }
  return uint32_t(bestId);
}

// Per chart of o.charts: the band and interior errors and texel phases (ChartFigures), and the
// band by (chart, nearest other chart) (PairFigures).
void chartFigures(const Frame& frame, const BandOptions& o, const ScalarImage& error, const HostImage& ownPatches,
                  const std::vector<uint8_t>& band, const std::vector<uint8_t>& interior, BandFigures* f) {
  const uint32_t w = frame.patch.width;
  const int radius = int(std::ceil(o.bandPixels));
  std::map<std::pair<uint32_t, uint32_t>, std::vector<float>> byPair;
  struct Gather {
    std::vector<float> bandError, interiorError, bandU, bandV, interiorU, interiorV;
  };
  std::vector<Gather> g(o.charts.size());
  const float scale = std::ldexp(1.0f, int(o.level));
  const auto phase = [scale](float t) {
    const float x = (t + 0.5f) / scale - 0.5f;  // level-0 texel-centre units to level-l ones
    return std::abs(x - std::round(x));
  };
  for (size_t i = 0; i < band.size(); ++i) {
    if (!band[i] && !interior[i]) continue;
    const float* p = &frame.patch.texels[i * 4];
    if (p[0] < 0.0f || std::isnan(error.values[i])) continue;
    const auto it = std::find(o.charts.begin(), o.charts.end(), uint32_t(p[0]));
    if (it == o.charts.end()) continue;
    Gather& c = g[size_t(it - o.charts.begin())];
    const glm::vec2 uv = o.sides->texelUv(p[1], p[2]);
    if (band[i]) {
      c.bandError.push_back(error.values[i]), c.bandU.push_back(phase(uv.x)), c.bandV.push_back(phase(uv.y));
      const uint32_t other = nearestOtherChart(ownPatches, uint32_t(i % w), uint32_t(i / w), radius);
      byPair[{uint32_t(p[0]), other}].push_back(error.values[i]);
    }
    if (interior[i])
      c.interiorError.push_back(error.values[i]), c.interiorU.push_back(phase(uv.x)), c.interiorV.push_back(phase(uv.y));
  }
  std::vector<ChartFigures>& out = f->charts;
  for (auto& [pair, values] : byPair) f->pairs.push_back({pair.first, pair.second, statsOf(std::move(values))});
  for (size_t k = 0; k < g.size(); ++k) {
    Gather& c = g[k];
    if (c.bandError.empty() && c.interiorError.empty()) continue;
    ChartFigures cf;
    cf.chart = o.charts[k];
    cf.bandPhase = {p99Of(std::move(c.bandU)), p99Of(std::move(c.bandV))};
    cf.interiorPhase = {p99Of(std::move(c.interiorU)), p99Of(std::move(c.interiorV))};
    cf.band = statsOf(std::move(c.bandError));
    cf.interior = statsOf(std::move(c.interiorError));
    out.push_back(cf);
  }
}

}  // namespace

BandFigures analyseFrame(const Frame& frame, const BandOptions& o, ScalarImage* errorOut) {
  const ScalarImage error = absDifference(frame.textured, frame.analytic);
  // Uncovered pixels carry a negative id (never one of the charts; no conversion to unsigned).
  const auto mine = [&](float id) {
    return o.charts.empty() ||
           (id >= 0.0f && std::find(o.charts.begin(), o.charts.end(), uint32_t(id)) != o.charts.end());
  };
  HostImage ownPatches = frame.patch;
  for (size_t i = 0; i < ownPatches.texelCount(); ++i)
    if (!mine(ownPatches.texels[i * 4])) ownPatches.texels[i * 4 + 3] = 0.0f;
  const ScalarImage near = distanceToCut(ownPatches, o.bandPixels);
  const uint32_t w = frame.patch.width, h = frame.patch.height;
  std::vector<uint8_t> cutPixels = idCutPixels(frame.patch);
  // Seams inside one chart: their pixels are cut pixels (for the interior), and those of the
  // camera's charts have a band of their own: within bandPixels - 1 of a marked pixel, which is
  // what the patch-id band is for a cut between two ids (the pixel beside the cut is 1 from the other).
  std::vector<uint8_t> jumps;
  std::vector<float> nearJump;
  const float jumpThreshold = o.sides && o.uvJumpTexels > 0 ? uvJumpPixels(frame.patch, *o.sides, o.uvJumpTexels, &jumps) : 0.0f;
  if (jumpThreshold > 0) {
    std::vector<uint8_t> ownJumps(jumps.size(), 0);
    for (size_t i = 0; i < jumps.size(); ++i) {
      cutPixels[i] = cutPixels[i] || jumps[i];
      ownJumps[i] = jumps[i] == 2 && ownPatches.texels[i * 4 + 3] > 0.5f;
    }
    nearJump = distanceToSources(ownJumps, w, h);
  }
  const std::vector<float> far = distanceToSources(cutPixels, w, h);
  BandFigures f;
  std::vector<uint8_t> band(error.values.size()), interior(error.values.size());
  for (size_t i = 0; i < band.size(); ++i) {
    const bool covered = frame.patch.texels[i * 4 + 3] > 0.5f;
    const bool own = ownPatches.texels[i * 4 + 3] > 0.5f;
    const bool besideJump = !nearJump.empty() && nearJump[i] <= o.bandPixels - 1.0f;
    band[i] = own && (near.values[i] <= o.bandPixels || besideJump);
    interior[i] = covered && far[i] > std::max(o.bandPixels, o.interiorFrom) + 1.0f;
    if (band[i] && o.sides && o.kinds != kAllBandKinds) {
      BandCutKind kind = BandCutKind::kVisible;
      float distance = 0;
      const float* p = &frame.patch.texels[i * 4];
      // A chart without sides (none classified) keeps its pixels: nothing to tell them from.
      if (o.sides->nearest(uint32_t(p[0]), o.sides->texelUv(p[1], p[2]), o.kinds, &kind, &distance) &&
          !(o.kinds & bandKindBit(kind))) {
        band[i] = 0;
        ++f.bandOtherKind;
      }
    }
    if (band[i] && o.sides && !o.corners.empty()) {
      const float* p = &frame.patch.texels[i * 4];
      const glm::vec2 uv = o.sides->texelUv(p[1], p[2]);
      for (const BandOptions::Footprint& c : o.corners)
        if (float(c.chart) == p[0] && glm::length(uv - c.uv) < c.radius) {
          band[i] = 0;
          ++f.bandCorner;
          break;
        }
    }
    if (band[i] && !(near.values[i] <= o.bandPixels)) ++f.bandSameChart;
  }
  f.band = errorStats(error, band);
  f.interior = errorStats(error, interior);
  std::vector<float> valueJumps, diffs;
  const auto diff = [&](size_t a, size_t b) {
    float m = 0;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(frame.textured.texels[a * 4 + c] - frame.textured.texels[b * 4 + c]));
    return m;
  };
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      if (frame.patch.texels[i * 4 + 3] <= 0.5f) continue;
      for (size_t j : {x + 1 < w ? i + 1 : i, y + 1 < h ? i + w : i}) {
        if (j == i || frame.patch.texels[j * 4 + 3] <= 0.5f) continue;
        const bool acrossJump = jumpThreshold > 0 && jumps[i] == 2 && jumps[j] == 2 &&
                                frame.patch.texels[i * 4] == frame.patch.texels[j * 4] &&
                                glm::length(o.sides->texelUv(frame.patch.texels[i * 4 + 1], frame.patch.texels[i * 4 + 2]) -
                                            o.sides->texelUv(frame.patch.texels[j * 4 + 1], frame.patch.texels[j * 4 + 2])) >
                                    jumpThreshold;
        if (frame.patch.texels[i * 4] != frame.patch.texels[j * 4] || acrossJump) {
          if (band[i] && band[j]) valueJumps.push_back(diff(i, j));
        } else if (interior[i] && interior[j]) {
          diffs.push_back(diff(i, j));
        }
      }
    }
  f.jump = statsOf(std::move(valueJumps));
  f.interiorDifference = statsOf(std::move(diffs));
  f.invisible = f.band.count > 0 && f.band.p99 <= f.interior.p99 + kInvisibleTolerance;
  if (o.sides && !o.charts.empty()) chartFigures(frame, o, error, ownPatches, band, interior, &f);
  if (errorOut) *errorOut = error;
  return f;
}

InteriorReference deferredReference(uint32_t pixelsPerTexel,
                                    const std::vector<std::pair<uint32_t, double>>& cameraFrames,
                                    std::vector<double> pool) {
  InteriorReference r;
  for (const std::pair<uint32_t, double>& f : cameraFrames)
    if (f.first < pixelsPerTexel && (r.pixelsPerTexel == 0 || f.first > r.pixelsPerTexel)) {
      r.pixelsPerTexel = f.first;
      r.cameraP99 = f.second;
    }
  if (!pool.empty()) {
    std::sort(pool.begin(), pool.end());
    r.pooledP99 = pool[pool.size() / 2];
  }
  if (r.cameraP99 >= 0 && (r.pooledP99 < 0 || r.cameraP99 <= r.pooledP99)) {
    r.source = InteriorReference::Source::kCamera;
    r.p99 = r.cameraP99;
  } else if (r.pooledP99 >= 0) {
    r.source = InteriorReference::Source::kPooled;
    r.p99 = r.pooledP99;
  }
  return r;
}

std::vector<ChartVerdict> judgeCharts(const BandFigures& frame, uint32_t pixelsPerTexel,
                                      const std::vector<std::pair<uint32_t, const BandFigures*>>& cameraFrames,
                                      double frameReference, size_t minInteriorPixels,
                                      const std::vector<std::pair<uint32_t, double>>& bounds) {
  // The candidates: this magnification and lower ones, the highest first (ties in the given order).
  std::vector<std::pair<uint32_t, const BandFigures*>> candidates;
  for (const auto& c : cameraFrames)
    if (c.first <= pixelsPerTexel && c.second) candidates.push_back(c);
  std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const auto boundOf = [&bounds](uint32_t chart) {
    double b = -1;
    for (const std::pair<uint32_t, double>& x : bounds)
      if (x.first == chart) b = std::max(b, x.second);
    return b;
  };
  // R(chart): (p99, magnification; 0 for the larger of frameReference and the chart's bound).
  const auto reference = [&](uint32_t chart) -> std::pair<double, uint32_t> {
    const auto own = std::find_if(frame.charts.begin(), frame.charts.end(),
                                  [chart](const ChartFigures& f) { return f.chart == chart; });
    const glm::vec2 bandPhase = own != frame.charts.end() && own->band.count > 0 ? own->bandPhase : glm::vec2(0.5f);
    for (const std::pair<uint32_t, const BandFigures*>& c : candidates) {
      const std::vector<ChartFigures>& charts = c.second->charts;
      const auto it = std::find_if(charts.begin(), charts.end(), [chart](const ChartFigures& f) { return f.chart == chart; });
      if (it != charts.end() && it->interior.count >= minInteriorPixels && reachesPhase(it->interiorPhase, bandPhase))
        return {it->interior.p99, c.first};
    }
    return {std::max(frameReference, boundOf(chart)), 0};
  };
  std::vector<ChartVerdict> out;
  for (const PairFigures& p : frame.pairs) {
    if (p.band.count == 0) continue;
    ChartVerdict v;
    v.chart = p.chart, v.other = p.other;
    v.bandPixels = p.band.count;
    v.bandP99 = p.band.p99;
    std::tie(v.chartP99, v.chartPixelsPerTexel) = reference(p.chart);
    std::tie(v.otherP99, v.otherPixelsPerTexel) = reference(p.other);
    v.chartBound = boundOf(p.chart), v.otherBound = boundOf(p.other);
    v.referenceP99 = std::max(v.chartP99, v.otherP99);
    v.invisible = v.referenceP99 < 0 || v.bandP99 <= v.referenceP99 + kInvisibleTolerance;
    out.push_back(v);
  }
  return out;
}

double bilinearErrorBound(glm::vec3 k, glm::vec3 a, glm::vec3 b, uint32_t level) {
  const double ka = glm::dot(k, a), kb = glm::dot(k, b);
  const double curvature = 0.5 * (ka * ka + kb * kb);  // max |f_ss| + max |f_tt| per level-0 texel step
  const double steps = std::ldexp(1.0, 2 * int(level));  // (2^l)^2
  return curvature * steps * (1.0 / 8.0 + (level > 0 ? 1.0 / 24.0 : 0.0)) + double(level + 1) * 0.5 / 255.0;
}

}  // namespace rectatlas::render
