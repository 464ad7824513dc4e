// Paper §5: maximal-rectangles packing, best-short-side-fit with rotation (Jylänki 2010).
#include "rectatlas/core/pack/max_rects.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "rectatlas/core/check.h"

namespace rectatlas::core::pack {

namespace {

struct Free {
  uint32_t x, y, w, h;
  bool contains(const Free& o) const {
    return o.x >= x && o.y >= y && o.x + o.w <= x + w && o.y + o.h <= y + h;
  }
};

std::vector<uint32_t> placementOrder(const std::vector<RectSize>& rects) {
  std::vector<uint32_t> order(rects.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const uint32_t la = std::max(rects[a].w, rects[a].h), lb = std::max(rects[b].w, rects[b].h);
    if (la != lb) return la > lb;
    const uint32_t sa = std::min(rects[a].w, rects[a].h), sb = std::min(rects[b].w, rects[b].h);
    if (sa != sb) return sa > sb;
    return a < b;
  });
  return order;
}

}  // namespace

PackResult packInto(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                    const PackOptions& options) {
  PackResult R;
  R.width = width, R.height = height;
  R.placements.resize(rects.size());
  for (const RectSize& r : rects) R.rectTexels += uint64_t(r.w) * r.h;
  std::vector<Free> free = {{0, 0, width, height}}, pieces;
  free.reserve(4 * rects.size() + 4);
  for (uint32_t i : placementOrder(rects)) {
    RA_CHECK(rects[i].w >= 1 && rects[i].h >= 1);
    // Best short side fit: the free rectangle whose smaller leftover is smallest, then larger.
    uint64_t bestShort = UINT64_MAX, bestLong = UINT64_MAX;
    uint32_t bestFree = UINT32_MAX;
    bool bestRot = false;
    for (uint32_t f = 0; f < free.size(); ++f) {
      const Free& F = free[f];
      for (int rot = 0; rot < (options.allowRotation ? 2 : 1); ++rot) {
        const uint32_t w = rot ? rects[i].h : rects[i].w, h = rot ? rects[i].w : rects[i].h;
        if (w > F.w || h > F.h) continue;
        const uint32_t dw = F.w - w, dh = F.h - h;
        const uint64_t s = std::min(dw, dh), l = std::max(dw, dh);
        if (s < bestShort || (s == bestShort && l < bestLong)) {
          bestShort = s, bestLong = l, bestFree = f, bestRot = rot;
        }
      }
    }
    if (bestFree == UINT32_MAX) return R;  // packed stays false
    const uint32_t w = bestRot ? rects[i].h : rects[i].w, h = bestRot ? rects[i].w : rects[i].h;
    const Free used{free[bestFree].x, free[bestFree].y, w, h};
    R.placements[i] = {used.x, used.y, bestRot};
    R.usedWidth = std::max(R.usedWidth, used.x + w);
    R.usedHeight = std::max(R.usedHeight, used.y + h);

    // Split every free rectangle the placement intersects into its (up to 4) maximal pieces.
    pieces.clear();
    for (uint32_t f = 0; f < free.size();) {
      const Free F = free[f];
      if (used.x >= F.x + F.w || used.x + used.w <= F.x || used.y >= F.y + F.h ||
          used.y + used.h <= F.y) {
        ++f;
        continue;
      }
      if (used.x > F.x) pieces.push_back({F.x, F.y, used.x - F.x, F.h});
      if (used.x + used.w < F.x + F.w)
        pieces.push_back({used.x + used.w, F.y, F.x + F.w - used.x - used.w, F.h});
      if (used.y > F.y) pieces.push_back({F.x, F.y, F.w, used.y - F.y});
      if (used.y + used.h < F.y + F.h)
        pieces.push_back({F.x, used.y + used.h, F.w, F.y + F.h - used.y - used.h});
      free[f] = free.back();
      free.pop_back();
    }
    // Keep only maximal pieces: drop a piece inside a surviving free rectangle or another piece.
    for (uint32_t a = 0; a < pieces.size(); ++a) {
      bool inside = false;
      for (const Free& F : free)
        if (F.contains(pieces[a])) {
          inside = true;
          break;
        }
      for (uint32_t b = 0; b < pieces.size() && !inside; ++b)
        if (b != a && pieces[b].contains(pieces[a]) && (!pieces[a].contains(pieces[b]) || b < a))
          inside = true;
      if (!inside) free.push_back(pieces[a]);
    }
  }
  R.packed = true;
  return R;
}

PackResult packAuto(const std::vector<RectSize>& rects, const PackOptions& options) {
  uint64_t area = 0;
  for (const RectSize& r : rects) area += uint64_t(r.w) * r.h;
  // Candidate sizes by increasing area (then squarer first).
  std::vector<std::pair<uint32_t, uint32_t>> sizes;
  if (options.powerOfTwo) {
    for (uint32_t w = 1; w <= options.maxSize; w *= 2)
      for (uint32_t h = 1; h <= options.maxSize; h *= 2)
        if (std::max(w, h) <= options.maxAspect * std::min(w, h)) sizes.push_back({w, h});
  } else {
    for (uint32_t s = 16; s <= options.maxSize; s += std::max<uint32_t>(16, s / 16))
      sizes.push_back({s, s});
  }
  std::stable_sort(sizes.begin(), sizes.end(), [](const auto& a, const auto& b) {
    const uint64_t aa = uint64_t(a.first) * a.second, ab = uint64_t(b.first) * b.second;
    if (aa != ab) return aa < ab;
    return a.first > b.first;  // wider first: deterministic
  });
  PackResult last;
  for (const auto& [w, h] : sizes) {
    if (uint64_t(w) * h < area) continue;
    last = packInto(rects, w, h, options);
    if (last.packed) return last;
  }
  return last;
}

std::string validate(const std::vector<RectSize>& rects, const PackResult& R) {
  if (R.placements.size() != rects.size()) return "placement count differs from rectangle count";
  struct Box {
    uint32_t x0, y0, x1, y1, i;
  };
  std::vector<Box> boxes;
  for (uint32_t i = 0; i < rects.size(); ++i) {
    const Placement& p = R.placements[i];
    const uint32_t w = p.rotated ? rects[i].h : rects[i].w, h = p.rotated ? rects[i].w : rects[i].h;
    if (uint64_t(p.x) + w > R.width || uint64_t(p.y) + h > R.height)
      return "rectangle " + std::to_string(i) + " leaves the atlas";
    boxes.push_back({p.x, p.y, p.x + w, p.y + h, i});
  }
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.x0 < b.x0; });
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = a + 1; b < boxes.size() && boxes[b].x0 < boxes[a].x1; ++b)
      if (boxes[b].y0 < boxes[a].y1 && boxes[a].y0 < boxes[b].y1)
        return "rectangles " + std::to_string(std::min(boxes[a].i, boxes[b].i)) + " and " +
               std::to_string(std::max(boxes[a].i, boxes[b].i)) + " overlap";
  return "";
}

}  // namespace rectatlas::core::pack
