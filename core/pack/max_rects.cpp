// Paper §5: maximal-rectangles packing, best-short-side-fit with rotation (Jylänki 2010); see
// max_rects.h for the tie-break and the structure-of-arrays scans.
#include "rectatlas/core/pack/max_rects.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <tuple>
#include <string>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::core::pack {

namespace {

struct Free {
  uint32_t x, y, w, h;
  bool contains(const Free& o) const {
    return o.x >= x && o.y >= y && o.x + o.w <= x + w && o.y + o.h <= y + h;
  }
};

constexpr uint32_t kMaxSide = 1u << 15;  // coordinates and leftovers fit 15 bits
constexpr int32_t kNone = INT32_MAX;

// The free rectangles as arrays (structure of arrays: the scans below vectorise).
struct FreeList {
  std::vector<int32_t> x, y, w, h;  // non-negative, < 2^15 + 1
  size_t size() const { return x.size(); }
  Free at(size_t i) const { return {uint32_t(x[i]), uint32_t(y[i]), uint32_t(w[i]), uint32_t(h[i])}; }
  void push(const Free& F) {
    x.push_back(int32_t(F.x)), y.push_back(int32_t(F.y)), w.push_back(int32_t(F.w)), h.push_back(int32_t(F.h));
  }
  void set(size_t i, const Free& F) {
    x[i] = int32_t(F.x), y[i] = int32_t(F.y), w[i] = int32_t(F.w), h[i] = int32_t(F.h);
  }
  void resize(size_t n) { x.resize(n), y.resize(n), w.resize(n), h.resize(n); }
  void removeSwap(size_t i) {  // the last one takes its place
    set(i, at(size() - 1));
    resize(size() - 1);
  }
};

// The key of placing a w x h rectangle into an fw x fh free one: (shorter leftover << 16 |
// longer leftover), kNone (INT32_MAX) when it does not fit. Arithmetic only (no branch): the
// loops below vectorise.
inline int32_t fitKey(int32_t fw, int32_t fh, int32_t w, int32_t h) {
  const int32_t dw = fw - w, dh = fh - h;
  const int32_t lo = dw < dh ? dw : dh, hi = dw < dh ? dh : dw;
  const int32_t miss = (dw | dh) >> 31;  // all bits when a leftover is negative
  return (((lo << 16) | hi) & ~miss) | (kNone & miss);
}

// Best short side fit, pass 1: the fitKey of every free rectangle for rw x rh into key0 (and,
// with Rotate, for rh x rw into key1); returns the least, kNone when none holds it.
template <bool Rotate>
int32_t bestFit(const FreeList& F, int32_t rw, int32_t rh, std::vector<int32_t>& key0,
                std::vector<int32_t>& key1) {
  const size_t n = F.size();
  key0.resize(n);
  key1.resize(Rotate ? n : 0);
  const int32_t *fw = F.w.data(), *fh = F.h.data();
  int32_t* k0 = key0.data();
  int32_t* k1 = key1.data();
  int32_t best = kNone;
  for (size_t i = 0; i < n; ++i) {
    k0[i] = fitKey(fw[i], fh[i], rw, rh);
    best = k0[i] < best ? k0[i] : best;
    if constexpr (Rotate) {
      k1[i] = fitKey(fw[i], fh[i], rh, rw);
      best = k1[i] < best ? k1[i] : best;
    }
  }
  return best;
}

// Pass 2, the ties of pass 1: the least position (y << 16 | x) among the free rectangles whose
// key is `fit`, unrotated (best[0]) and rotated (best[1]); kNone where there is none.
template <bool Rotate>
std::array<int32_t, 2> bestPosition(const FreeList& F, const std::vector<int32_t>& key0,
                                    const std::vector<int32_t>& key1, int32_t fit) {
  const size_t n = F.size();
  const int32_t *fx = F.x.data(), *fy = F.y.data(), *k0 = key0.data(), *k1 = key1.data();
  int32_t best0 = kNone, best1 = kNone;
  for (size_t i = 0; i < n; ++i) {
    const int32_t pos = (fy[i] << 16) | fx[i];
    const int32_t m0 = -int32_t(k0[i] == fit);  // all bits on a match
    const int32_t p0 = (pos & m0) | (kNone & ~m0);
    best0 = p0 < best0 ? p0 : best0;
    if constexpr (Rotate) {
      const int32_t m1 = -int32_t(k1[i] == fit);
      const int32_t p1 = (pos & m1) | (kNone & ~m1);
      best1 = p1 < best1 ? p1 : best1;
    }
  }
  return {best0, best1};
}

// Per free rectangle: 2 when it intersects the placement [x0, x1) x [y0, y1), 1 when it touches
// it along a side (overlapping that side's span), else 0.
void classify(const FreeList& F, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
              std::vector<uint8_t>& flag) {
  const size_t n = F.size();
  flag.resize(n + 8);
  const int32_t *fx = F.x.data(), *fy = F.y.data(), *fw = F.w.data(), *fh = F.h.data();
  uint8_t* out = flag.data();
  for (size_t i = 0; i < n; ++i) {
    const int32_t ex = fx[i] + fw[i], ey = fy[i] + fh[i];
    const int32_t overlapX = (x0 < ex) & (fx[i] < x1), overlapY = (y0 < ey) & (fy[i] < y1);
    const int32_t touchX = (ex == x0) | (fx[i] == x1), touchY = (ey == y0) | (fy[i] == y1);
    out[i] = uint8_t(((overlapX & overlapY) << 1) | (overlapY & touchX) | (overlapX & touchY));
  }
  std::fill(flag.begin() + n, flag.end(), 0);
}

}  // namespace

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

namespace {

// An unpacked result for `rects` in width x height: sizes checked, rectTexels summed.
// \throw InvalidInput when a side is above kMaxSide.
PackResult emptyResult(const std::vector<RectSize>& rects, uint32_t width, uint32_t height) {
  PackResult R;
  R.width = width, R.height = height;
  R.placements.resize(rects.size());
  if (width > kMaxSide || height > kMaxSide)
    throw InvalidInput("packing: atlas " + std::to_string(width) + " x " + std::to_string(height) +
                       " has a side above " + std::to_string(kMaxSide) + " texels");
  for (const RectSize& r : rects) {
    RA_CHECK(r.w >= 1 && r.h >= 1);
    R.rectTexels += uint64_t(r.w) * r.h;
  }
  return R;
}

// The default placement (variant 0), the fast path of the header comment.
PackResult packDefault(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                       const PackOptions& options) {
  PackResult R = emptyResult(rects, width, height);
  const std::vector<uint32_t> order = placementOrder(rects);
  const bool rotation = options.allowRotation;
  // Usefulness thresholds: a free rectangle that cannot hold the smallest of the rectangles still
  // to place can never be chosen, and neither can anything inside it, so it is dropped (with
  // rotation: its shorter / longer side below every remaining shorter / longer side; without:
  // its width / height below every remaining width / height). Suffix minima over the order.
  const size_t n = order.size();
  std::vector<uint32_t> minA(n + 1, UINT32_MAX), minB(n + 1, UINT32_MAX);
  for (size_t k = n; k-- > 0;) {
    const RectSize& r = rects[order[k]];
    const uint32_t a = rotation ? std::min(r.w, r.h) : r.w, b = rotation ? std::max(r.w, r.h) : r.h;
    minA[k] = std::min(minA[k + 1], a), minB[k] = std::min(minB[k + 1], b);
  }
  auto useless = [&](const Free& F, size_t k) {
    const uint32_t a = rotation ? std::min(F.w, F.h) : F.w, b = rotation ? std::max(F.w, F.h) : F.h;
    return a < minA[k] || b < minB[k];
  };

  FreeList free;
  std::vector<Free> pieces, neighbours;
  std::vector<uint32_t> hits;
  std::vector<uint8_t> flag;
  std::vector<int32_t> key0, key1;
  if (width > 0 && height > 0) free.push({0, 0, width, height});
  for (size_t k = 0; k < n; ++k) {
    const uint32_t i = order[k];
    const uint32_t rw = rects[i].w, rh = rects[i].h;
    if (k > 0 && (minA[k] != minA[k - 1] || minB[k] != minB[k - 1])) {
      // The thresholds grew: drop what became useless (for every later rectangle too).
      size_t kept = 0;
      for (size_t f = 0; f < free.size(); ++f)
        if (!useless(free.at(f), k)) free.set(kept++, free.at(f));
      free.resize(kept);
    }
    if (rw > kMaxSide || rh > kMaxSide) return R;  // cannot fit; keeps the keys' fields exact
    // Best short side fit: the free rectangle whose smaller leftover is smallest, then larger,
    // then the lowest, then the leftmost position, unrotated first.
    const int32_t fit = rotation ? bestFit<true>(free, int32_t(rw), int32_t(rh), key0, key1)
                                 : bestFit<false>(free, int32_t(rw), int32_t(rh), key0, key1);
    if (fit == kNone) return R;  // packed stays false
    const std::array<int32_t, 2> pos = rotation ? bestPosition<true>(free, key0, key1, fit)
                                                : bestPosition<false>(free, key0, key1, fit);
    const bool rotated = pos[1] < pos[0];  // unrotated first on a tie
    const uint32_t at = uint32_t(pos[rotated]);
    const uint32_t w = rotated ? rh : rw, h = rotated ? rw : rh;
    const Free used{at & 0xffffu, at >> 16, w, h};
    R.placements[i] = {used.x, used.y, rotated};
    R.usedWidth = std::max(R.usedWidth, used.x + w);
    R.usedHeight = std::max(R.usedHeight, used.y + h);

    // Split every free rectangle the placement intersects into its (up to 4) maximal pieces,
    // keeping the pieces that can still hold a later rectangle. A piece lies beside the
    // placement (one of its sides on the placement's side line, across from it), so a surviving
    // free rectangle that contains a piece overlaps that line and cannot cross it: it touches
    // the placement. Only those `neighbours` are tested for containment below.
    const uint32_t ux1 = used.x + w, uy1 = used.y + h;
    classify(free, int32_t(used.x), int32_t(used.y), int32_t(ux1), int32_t(uy1), flag);
    pieces.clear();
    neighbours.clear();
    hits.clear();
    for (size_t f = 0; f < free.size(); f += 8) {
      uint64_t word;
      std::memcpy(&word, flag.data() + f, 8);
      if (word == 0) continue;  // eight far-away rectangles
      for (size_t g = f; g < std::min(f + 8, free.size()); ++g) {
        if (flag[g] == 1) neighbours.push_back(free.at(g));
        if (flag[g] != 2) continue;
        hits.push_back(uint32_t(g));
        const Free F = free.at(g);
        const Free cut[4] = {{F.x, F.y, used.x - F.x, F.h},
                             {ux1, F.y, F.x + F.w - ux1, F.h},
                             {F.x, F.y, F.w, used.y - F.y},
                             {F.x, uy1, F.w, F.y + F.h - uy1}};
        const bool exists[4] = {used.x > F.x, ux1 < F.x + F.w, used.y > F.y, uy1 < F.y + F.h};
        for (int c = 0; c < 4; ++c)
          if (exists[c] && !useless(cut[c], k + 1)) pieces.push_back(cut[c]);
      }
    }
    for (size_t j = hits.size(); j-- > 0;) free.removeSwap(hits[j]);  // highest index first
    // Keep only maximal pieces: drop a piece inside a surviving free rectangle or another piece.
    for (uint32_t a = 0; a < pieces.size(); ++a) {
      const Free& P = pieces[a];
      bool inside = false;
      for (size_t f = 0; f < neighbours.size() && !inside; ++f) inside = neighbours[f].contains(P);
      for (uint32_t b = 0; b < pieces.size() && !inside; ++b)
        if (b != a && pieces[b].contains(P) && (!P.contains(pieces[b]) || b < a)) inside = true;
      if (!inside) free.push(P);
    }
  }
  R.packed = true;
  return R;
}

}  // namespace

std::vector<uint32_t> variantOrder(const std::vector<RectSize>& rects, uint32_t sort) {
  if (sort == 0) return placementOrder(rects);
  auto key = [&](const RectSize& r) -> uint64_t {
    switch (sort) {
      case 1: return uint64_t(r.w) * r.h;
      case 2: return std::min(r.w, r.h);
      case 3: return uint64_t(r.w) + r.h;
      case 4: return r.w;
      default: return r.h;
    }
  };
  std::vector<uint32_t> order = placementOrder(rects);  // the ties: longer, shorter side, index
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return key(rects[a]) > key(rects[b]); });
  return order;
}

PackResult packVariant(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                       const PackOptions& options, uint32_t variant) {
  RA_CHECK(variant < kPackVariants);
  PackResult R = emptyResult(rects, width, height);
  R.variant = variant;
  const uint32_t rule = variant % 5;
  std::vector<Free> free, next, placed;
  if (width > 0 && height > 0) free.push_back({0, 0, width, height});
  // The contact of a w x h placement at (x, y) with the atlas border and the placed rectangles.
  auto contact = [&](uint64_t x, uint64_t y, uint64_t w, uint64_t h) {
    uint64_t c = 0;
    if (x == 0 || x + w == width) c += h;
    if (y == 0 || y + h == height) c += w;
    for (const Free& P : placed) {
      if (P.x == x + w || P.x + P.w == x)
        c += uint64_t(std::max<int64_t>(0, int64_t(std::min<uint64_t>(P.y + P.h, y + h)) -
                                               int64_t(std::max<uint64_t>(P.y, y))));
      if (P.y == y + h || P.y + P.h == y)
        c += uint64_t(std::max<int64_t>(0, int64_t(std::min<uint64_t>(P.x + P.w, x + w)) -
                                               int64_t(std::max<uint64_t>(P.x, x))));
    }
    return c;
  };
  for (uint32_t i : variantOrder(rects, variant / 5)) {
    using Key = std::tuple<uint64_t, uint64_t, uint32_t, uint32_t, int>;
    Key best{UINT64_MAX, UINT64_MAX, 0, 0, 0};
    bool found = false;
    for (const Free& F : free)
      for (int rot = 0; rot < (options.allowRotation ? 2 : 1); ++rot) {
        const uint32_t w = rot ? rects[i].h : rects[i].w, h = rot ? rects[i].w : rects[i].h;
        if (w > F.w || h > F.h) continue;
        const uint64_t dw = F.w - w, dh = F.h - h, lo = std::min(dw, dh), hi = std::max(dw, dh);
        Key k;
        switch (rule) {
          case 0: k = {lo, hi, F.y, F.x, rot}; break;
          case 1: k = {hi, lo, F.y, F.x, rot}; break;
          case 2: k = {uint64_t(F.w) * F.h - uint64_t(w) * h, lo, F.y, F.x, rot}; break;
          case 3: k = {uint64_t(F.y) + h, F.x, F.y, F.x, rot}; break;
          default: k = {UINT64_MAX - contact(F.x, F.y, w, h), 0, F.y, F.x, rot}; break;
        }
        if (!found || k < best) best = k, found = true;
      }
    if (!found) return R;  // packed stays false
    const int rot = std::get<4>(best);
    const Free u{std::get<3>(best), std::get<2>(best), rot ? rects[i].h : rects[i].w,
                 rot ? rects[i].w : rects[i].h};
    R.placements[i] = {u.x, u.y, rot == 1};
    R.usedWidth = std::max(R.usedWidth, u.x + u.w);
    R.usedHeight = std::max(R.usedHeight, u.y + u.h);
    placed.push_back(u);
    next.clear();
    for (const Free& F : free) {
      if (u.x >= F.x + F.w || u.x + u.w <= F.x || u.y >= F.y + F.h || u.y + u.h <= F.y) {
        next.push_back(F);
        continue;
      }
      if (u.x > F.x) next.push_back({F.x, F.y, u.x - F.x, F.h});
      if (u.x + u.w < F.x + F.w) next.push_back({u.x + u.w, F.y, F.x + F.w - u.x - u.w, F.h});
      if (u.y > F.y) next.push_back({F.x, F.y, F.w, u.y - F.y});
      if (u.y + u.h < F.y + F.h) next.push_back({F.x, u.y + u.h, F.w, F.y + F.h - u.y - u.h});
    }
    free.clear();
    for (size_t a = 0; a < next.size(); ++a) {
      bool inside = false;
      for (size_t b = 0; b < next.size() && !inside; ++b)
        inside = b != a && next[b].contains(next[a]) && (!next[a].contains(next[b]) || b < a);
      if (!inside) free.push_back(next[a]);
    }
  }
  R.packed = true;
  return R;
}

PackResult packInto(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                    const PackOptions& options) {
  PackResult R = packDefault(rects, width, height, options);
  if (R.packed || rects.size() < 2 || rects.size() > options.variantLimit) return R;
  for (uint32_t v = 1; v < kPackVariants; ++v) {
    PackResult V = packVariant(rects, width, height, options, v);
    if (V.packed) return V;
  }
  return R;
}

PackResult packAuto(const std::vector<RectSize>& rects, const PackOptions& options) {
  uint64_t area = 0;
  for (const RectSize& r : rects) area += uint64_t(r.w) * r.h;
  // Candidate sizes by increasing area (then squarer first).
  std::vector<std::pair<uint32_t, uint32_t>> sizes;
  const uint32_t maxSize = std::min(options.maxSize, kMaxSide);
  if (options.powerOfTwo) {
    for (uint32_t w = 1; w <= maxSize; w *= 2)
      for (uint32_t h = 1; h <= maxSize; h *= 2)
        if (std::max(w, h) <= options.maxAspect * std::min(w, h)) sizes.push_back({w, h});
  } else {
    for (uint32_t s = 16; s <= maxSize; s += std::max<uint32_t>(16, s / 16))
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
