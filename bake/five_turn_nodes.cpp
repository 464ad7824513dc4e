// The relation at nodes of five quarter turns (five_turn_nodes.h; paper §4.3, §5): the nodes, found
// from the atlas's cuts and seam edges, the least-squares operators over the lookups on their three
// cuts, and their application to float images and to 8-bit / 16-bit codes.
#include "rectatlas/bake/five_turn_nodes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

#include "rectatlas/bake/seam_check.h"
#include "rectatlas/core/check.h"

namespace rectatlas::bake {

namespace {

struct Leaf {
  const TexelPad* pad = nullptr;
  bool firstIsA = true;  // the unit's first patch is the pad's A side
};

// Solves N x = M (N n x n, M n x m, both row-major; x overwrites M) by Gaussian elimination with
// partial pivoting. N is symmetric positive definite here (normal equations plus a ridge).
void solveInPlace(std::vector<double> N, size_t n, std::vector<double>& M, size_t m) {
  for (size_t c = 0; c < n; ++c) {
    size_t piv = c;
    for (size_t r = c + 1; r < n; ++r)
      if (std::abs(N[r * n + c]) > std::abs(N[piv * n + c])) piv = r;
    if (piv != c) {
      for (size_t k = 0; k < n; ++k) std::swap(N[c * n + k], N[piv * n + k]);
      for (size_t k = 0; k < m; ++k) std::swap(M[c * m + k], M[piv * m + k]);
    }
    const double d = N[c * n + c];
    RA_CHECK(std::abs(d) > 0);
    for (size_t r = 0; r < n; ++r) {
      if (r == c || N[r * n + c] == 0) continue;
      const double f = N[r * n + c] / d;
      for (size_t k = c; k < n; ++k) N[r * n + k] -= f * N[c * n + k];
      for (size_t k = 0; k < m; ++k) M[r * m + k] -= f * M[c * m + k];
    }
  }
  for (size_t r = 0; r < n; ++r)
    for (size_t k = 0; k < m; ++k) M[r * m + k] /= N[r * n + r];
}

// The float MIP chain's bilinear lookup (box means of 2^j x 2^j level-0 texels, the sampler's
// clamp at the image's edges) as weights on level-0 texels; q in level-0 texel-centre units.
void lookupWeights(uint32_t width, uint32_t height, uint32_t j, glm::dvec2 q, std::map<uint32_t, double>& w) {
  w.clear();
  const double s = std::ldexp(1.0, -int(j));
  const int lw = int(std::max(1u, width >> j)), lh = int(std::max(1u, height >> j));
  const double x = (q.x + 0.5) * s - 0.5, y = (q.y + 0.5) * s - 0.5;
  const double x0 = std::floor(x), y0 = std::floor(y), fx = x - x0, fy = y - y0;
  const int side = 1 << j;
  const double share = 1.0 / double(side * side);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const double b = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      if (b == 0) continue;
      const int X = std::clamp(int(x0) + dx, 0, lw - 1), Y = std::clamp(int(y0) + dy, 0, lh - 1);
      for (int v = 0; v < side; ++v)
        for (int u = 0; u < side; ++u) {
          const uint32_t tx = uint32_t(X * side + u), ty = uint32_t(Y * side + v);
          if (tx < width && ty < height) w[ty * width + tx] += b * share;
        }
    }
}

}  // namespace

std::vector<FiveTurnRelation> findFiveTurnNodes(const BakeAtlas& atlas, const TexelSamples& samples, uint32_t* skipped,
                                                uint32_t* unlisted) {
  std::vector<FiveTurnRelation> out;
  if (skipped) *skipped = 0;
  if (unlisted) *unlisted = 0;
  // The atlas's own list (bakeAtlasOf, atlas.json): its three cuts -> the corner patch.
  std::map<std::array<uint32_t, 3>, uint32_t> listed;
  for (const FiveTurnSite& site : atlas.fiveTurnSites) listed[site.cuts] = site.corner;
  std::map<std::array<uint32_t, 3>, bool> matched;
  const int P = int(1u << atlas.mipLevel) / 2;
  if (atlas.mipLevel == 0 || P < 1 || samples.triangle.size() != atlas.texelCount()) return out;
  // Patches (with V's UV in each), x1 cuts and seam edges at every vertex of a seam edge.
  struct At {
    std::vector<uint32_t> patches;
    std::vector<glm::dvec2> uvs;
    std::vector<int32_t> cuts;
    std::vector<size_t> edges;
    bool other = false;  // a seam edge at V that is no x1 cut
  };
  const std::vector<SeamEdge> edges = findSeamEdges(atlas);
  std::map<uint32_t, At> at;
  for (size_t k = 0; k < edges.size(); ++k) {
    const SeamEdge& e = edges[k];
    for (const uint32_t v : {e.v0, e.v1}) {
      At& a = at[v];
      if (e.kind != CutKind::kInvisibleX1 || e.cut < 0) {
        a.other = true;
        continue;
      }
      const auto add = [&](uint32_t p, glm::vec2 uv) {
        if (std::find(a.patches.begin(), a.patches.end(), p) == a.patches.end()) a.patches.push_back(p), a.uvs.emplace_back(uv);
      };
      add(atlas.trianglePatch[e.triangleA], v == e.v0 ? e.uvA0 : e.uvA1);
      add(atlas.trianglePatch[e.triangleB], v == e.v0 ? e.uvB0 : e.uvB1);
      if (std::find(a.cuts.begin(), a.cuts.end(), e.cut) == a.cuts.end()) a.cuts.push_back(e.cut);
      a.edges.push_back(k);
    }
  }
  const auto texelAt = [&](glm::dvec2 q) -> int64_t {
    const double x = std::round(q.x), y = std::round(q.y);
    if (x < 0 || y < 0 || x >= atlas.width || y >= atlas.height) return -1;
    return int64_t(y) * atlas.width + int64_t(x);
  };
  const auto centre = [&](uint32_t t) { return glm::dvec2(t % atlas.width, t / atlas.width); };
  for (const auto& entry : at) {  // no structured binding: clang 14 rejects lambdas capturing one
    const uint32_t v = entry.first;
    const At& a = entry.second;
    if (a.other || a.patches.size() != 3 || a.cuts.size() != 3) continue;
    int listedCorner = -1;  // index into a.patches of the listed corner patch
    if (atlas.fiveTurnListed) {
      std::array<uint32_t, 3> key = {uint32_t(a.cuts[0]), uint32_t(a.cuts[1]), uint32_t(a.cuts[2])};
      std::sort(key.begin(), key.end());
      const auto it = listed.find(key);
      if (it == listed.end()) continue;
      matched[key] = true;
      for (int k = 0; k < 3; ++k)
        if (a.patches[size_t(k)] == it->second) listedCorner = k;
      if (listedCorner < 0) {
        if (skipped) ++*skipped;
        continue;
      }
    }
    // V must be a texel corner in every frame (l >= 1: boundaries on texel edges).
    bool corner = true;
    for (const glm::dvec2& uv : a.uvs)
      corner = corner && std::abs(uv.x - std::floor(uv.x) - 0.5) < 1e-4 && std::abs(uv.y - std::floor(uv.y) - 0.5) < 1e-4;
    if (!corner) continue;
    // Covered cells of each patch among the (2P)^2 around V in its own frame: P^2 for the corner,
    // 2 P^2 (a half plane, its inward normal) for a straight side.
    int C = -1;
    bool shape = true;
    glm::dvec2 normal[3];
    for (int k = 0; k < 3 && shape; ++k) {
      int count = 0, sx = 0, sy = 0;
      for (int i = -P; i < P; ++i)
        for (int j = -P; j < P; ++j) {
          const int64_t t = texelAt(a.uvs[size_t(k)] + glm::dvec2(i + 0.5, j + 0.5));
          if (t < 0 || samples.triangle[size_t(t)] == kNoTriangle ||
              atlas.trianglePatch[samples.triangle[size_t(t)]] != a.patches[size_t(k)])
            continue;
          ++count, sx += i < 0 ? -1 : 1, sy += j < 0 ? -1 : 1;
        }
      if (count == P * P && C < 0) C = k;
      else if (count != 2 * P * P) shape = false;  // a second corner: a flat T-node or valence 3
      normal[k] = std::abs(sx) > std::abs(sy) ? glm::dvec2(sx > 0 ? 1 : -1, 0) : glm::dvec2(0, sy > 0 ? 1 : -1);
    }
    if (atlas.fiveTurnListed && (!shape || C != listedCorner)) {  // the texels disagree with the layout
      if (skipped) ++*skipped;
      continue;
    }
    if (!shape || C < 0) continue;  // not five quarter turns
    const int S1 = (C + 1) % 3, S2 = (C + 2) % 3;
    const auto patchOfTexel = [&](uint32_t t) {
      for (int k = 0; k < 3; ++k)
        if (atlas.patches[a.patches[size_t(k)]].contains(t % atlas.width, t / atlas.width)) return k;
      return -1;
    };
    const auto nearV = [&](uint32_t t, int k) {
      const glm::dvec2 o = centre(t) - a.uvs[size_t(k)];
      return std::abs(o.x) < P && std::abs(o.y) < P;
    };
    // The end unit at V of the cut between patches i and j, by leaf along + P layer seen from i.
    const auto unitOf = [&](int i, int j, std::vector<Leaf>& leaves) {
      leaves.assign(size_t(P * P), Leaf{});
      for (const int32_t c : a.cuts)
        for (const TexelPad& pad : atlas.cuts[size_t(c)].pads) {
          const int pa = patchOfTexel(pad.inA), pb = patchOfTexel(pad.inB);
          if (!((pa == i && pb == j) || (pa == j && pb == i))) continue;
          const uint32_t in = pa == i ? pad.inA : pad.inB, other = pa == i ? pad.inB : pad.inA;
          if (!nearV(in, i) || !nearV(other, j)) continue;
          const glm::dvec2 o = centre(in) - a.uvs[size_t(i)];
          const double across = std::abs(glm::dot(o, normal[i])), along = std::abs(o.x) + std::abs(o.y) - across;
          const size_t leaf = size_t(int(along) + P * int(across));
          if (leaf < leaves.size()) leaves[leaf] = {&pad, pa == i};
        }
      for (const Leaf& l : leaves)
        if (!l.pad) return false;
      return true;
    };
    std::vector<Leaf> u13, u23, u12;
    if (!unitOf(S1, C, u13) || !unitOf(S2, C, u23) || !unitOf(S1, S2, u12)) {
      if (skipped) ++*skipped;
      continue;
    }
    const auto in = [](const Leaf& l, bool first) { return l.firstIsA == first ? l.pad->inA : l.pad->inB; };
    // X: C's inside cell of leaf q (of unit S1/C) mirrored through V.
    const size_t U = u13.size();
    std::vector<uint32_t> x(U);
    bool inside = true;
    for (size_t q = 0; q < U && inside; ++q) {
      const int64_t t = texelAt(2.0 * a.uvs[size_t(C)] - centre(in(u13[q], false)));
      inside = t >= 0 && atlas.patches[a.patches[size_t(C)]].contains(uint32_t(t) % atlas.width, uint32_t(t) / atlas.width) &&
               samples.triangle[size_t(t)] == kNoTriangle;
      if (inside) x[q] = uint32_t(t);
    }
    if (!inside) {
      if (skipped) ++*skipped;
      continue;
    }
    FiveTurnRelation rel;
    rel.vertex = v;
    for (const int32_t cut : a.cuts)
      for (const TexelPad& pad : atlas.cuts[size_t(cut)].pads)
        if (&pad == u12[0].pad) rel.cut = cut;
    for (size_t q = 0; q < U; ++q) rel.pads1.push_back(*u13[q].pad), rel.pads2.push_back(*u23[q].pad);
    rel.corner = x;

    // Unknowns u: delta_1 (leaves 0 .. U-1), delta_2 (U .. 2U-1), X (2U .. 3U-1). A padding texel
    // of the two units is base + delta, X is its unknown, every other texel an input.
    const size_t n = 3 * U;
    std::map<uint32_t, std::pair<size_t, uint32_t>> padOf;  // texel -> (unknown, base texel)
    std::map<uint32_t, size_t> cornerOf;
    for (size_t q = 0; q < U; ++q) {
      padOf[rel.pads1[q].padA] = {q, rel.pads1[q].inB}, padOf[rel.pads1[q].padB] = {q, rel.pads1[q].inA};
      padOf[rel.pads2[q].padA] = {U + q, rel.pads2[q].inB}, padOf[rel.pads2[q].padB] = {U + q, rel.pads2[q].inA};
      cornerOf[x[q]] = 2 * U + q;
    }
    std::map<uint32_t, size_t> inputIndex;
    const auto input = [&](uint32_t t) {
      const auto it = inputIndex.emplace(t, rel.inputs.size());
      if (it.second) rel.inputs.push_back(t);
      return it.first->second;
    };
    // Rows r = a . u + f . v (v: the image at the inputs), weight omega; `pads` false: the pads of
    // the two units are inputs too (the operator for X given the rest).
    struct Row {
      std::vector<double> a;
      std::map<size_t, double> f;
      double omega = 1;
    };
    std::vector<Row> rows[2];  // [0]: with the pads unknown, [1]: X alone unknown
    std::map<uint32_t, double> wA, wB;
    for (const size_t k : a.edges) {
      const SeamEdge& e = edges[k];
      const bool first = e.v0 == v;
      const glm::dvec2 a0(first ? e.uvA0 : e.uvA1), a1(first ? e.uvA1 : e.uvA0);
      const glm::dvec2 b0(first ? e.uvB0 : e.uvB1), b1(first ? e.uvB1 : e.uvB0);
      for (uint32_t j = 0; j <= atlas.mipLevel; ++j)
        for (int step = 0; step <= 8; ++step) {
          // Points on the cut 0 .. 2 level-j texels from V, every quarter texel.
          const double t = double(step) * std::ldexp(1.0, int(j)) / 4.0 / double(e.texelsA);
          if (t > 1) break;
          lookupWeights(atlas.width, atlas.height, j, a0 + t * (a1 - a0), wA);
          lookupWeights(atlas.width, atlas.height, j, b0 + t * (b1 - b0), wB);
          for (int mode = 0; mode < 2; ++mode) {
            Row jump, biasA, biasB;
            jump.a.assign(n, 0.0), biasA.a.assign(n, 0.0), biasB.a.assign(n, 0.0);
            // The jump between the sides weighs kFiveTurnJumpWeight, the bias of a side's lookup
            // from its pads' continued-point offsets 1 (five_turn_nodes.h).
            jump.omega = kFiveTurnJumpWeight;
            bool touches = false;
            const auto add = [&](const std::map<uint32_t, double>& w, double sign, Row& bias) {
              for (const auto& tw : w) {
                const auto c = cornerOf.find(tw.first);
                const auto p = padOf.find(tw.first);
                if (c != cornerOf.end()) {
                  jump.a[c->second] += sign * tw.second, touches = true;
                } else if (p != padOf.end() && mode == 0) {
                  jump.a[p->second.first] += sign * tw.second;
                  jump.f[input(p->second.second)] += sign * tw.second;
                  bias.a[p->second.first] += tw.second;  // bias = a . (u - u0), u0 = padA - inB
                  const size_t u = p->second.first;
                  const TexelPad& pad = u < U ? rel.pads1[u] : rel.pads2[u - U];
                  bias.f[input(pad.padA)] -= tw.second, bias.f[input(pad.inB)] += tw.second;
                  touches = true;
                } else {
                  jump.f[input(tw.first)] += sign * tw.second;
                }
              }
            };
            add(wA, 1.0, biasA);
            add(wB, -1.0, biasB);
            if (!touches) continue;
            rows[mode].push_back(std::move(jump));
            if (mode == 0) rows[0].push_back(std::move(biasA)), rows[0].push_back(std::move(biasB));
          }
        }
    }
    // A ridge towards relation (2) for X (X = in_S1(beside S2) + in_S2(beside S1) + delta_3 -
    // in_S2(beside C) - delta_2, pointwise; lookups read only block sums of X's far leaves) and a
    // tiny one towards the pads' own offsets.
    constexpr double kRidgeX = 1e-3, kRidgePads = 1e-6;
    for (int mode = 0; mode < 2; ++mode)
      for (size_t q = 0; q < U; ++q) {
        Row r;
        r.a.assign(n, 0.0);
        r.omega = kRidgeX;
        r.a[2 * U + q] = 1;
        r.f[input(in(u12[q], true))] -= 1, r.f[input(in(u12[q], false))] -= 1;
        r.f[input(u12[q].pad->padA)] -= 1, r.f[input(u12[q].pad->inB)] += 1;
        r.f[input(in(u23[q], true))] += 1;
        if (mode == 1) r.f[input(rel.pads2[q].padA)] += 1, r.f[input(rel.pads2[q].inB)] -= 1;
        else r.a[U + q] += 1;  // - delta_2 moved to the unknowns' side
        rows[mode].push_back(r);
        if (mode == 0)
          for (const size_t k : {q, U + q}) {
            Row d;
            d.a.assign(n, 0.0);
            d.omega = kRidgePads;
            d.a[k] = 1;
            const TexelPad& pad = k < U ? rel.pads1[q] : rel.pads2[q];
            d.f[input(pad.padA)] -= 1, d.f[input(pad.inB)] += 1;
            rows[0].push_back(d);
          }
      }
    // Normal equations N u = -sum omega a f^T v: solve for the operators.
    const size_t m = rel.inputs.size();
    for (int mode = 0; mode < 2; ++mode) {
      const size_t lo = mode == 0 ? 0 : 2 * U, k = n - lo;
      std::vector<double> N(k * k, 0.0), M(k * m, 0.0);
      for (const Row& r : rows[mode]) {
        for (size_t i = 0; i < k; ++i) {
          const double ai = r.a[lo + i];
          if (ai == 0) continue;
          for (size_t c = 0; c < k; ++c) N[i * k + c] += r.omega * ai * r.a[lo + c];
          for (const auto& fv : r.f) M[i * m + fv.first] -= r.omega * ai * fv.second;
        }
      }
      solveInPlace(N, k, M, m);
      (mode == 0 ? rel.solve : rel.cornerOf) = std::move(M);
    }
    out.push_back(std::move(rel));
    if (!atlas.fiveTurnListed && unlisted) ++*unlisted;
  }
  // Listed nodes no vertex of the seam edges matched.
  if (skipped) *skipped += uint32_t(listed.size() - matched.size());
  return out;
}

FiveTurnReport applyFiveTurnNodes(const BakeAtlas& atlas, const TexelSamples& samples, Image& image) {
  (void)atlas;
  FiveTurnReport report;
  report.skipped = samples.fiveTurnSkipped;
  report.unlisted = samples.fiveTurnUnlisted;
  const uint32_t ch = image.channels;
  std::vector<double> v, u;
  for (const FiveTurnRelation& rel : samples.fiveTurn) {
    const size_t U = rel.corner.size(), n = 3 * U, m = rel.inputs.size();
    for (uint32_t c = 0; c < ch; ++c) {
      v.resize(m);
      for (size_t k = 0; k < m; ++k) {
        const float f = image.texel(rel.inputs[k])[c];
        v[k] = std::isfinite(f) ? double(f) : 0.0;
      }
      u.assign(n, 0.0);
      for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < m; ++k) u[i] += rel.solve[i * m + k] * v[k];
      for (size_t q = 0; q < U; ++q) {
        for (const TexelPad* pad : {&rel.pads1[q], &rel.pads2[q]}) {
          const double d = u[pad == &rel.pads1[q] ? q : U + q];
          image.texel(pad->padA)[c] = float(double(image.texel(pad->inB)[c]) + d);
          image.texel(pad->padB)[c] = float(double(image.texel(pad->inA)[c]) + d);
        }
        image.texel(rel.corner[q])[c] = float(u[2 * U + q]);
      }
    }
    report.nodes.push_back({rel.vertex, rel.cut});
  }
  return report;
}

uint32_t enforceFiveTurnCodes(const TexelSamples& samples, const Image& image, uint32_t maxCode, std::vector<uint16_t>& codes) {
  uint32_t changed = 0;
  const uint32_t ch = image.channels;
  for (const FiveTurnRelation& rel : samples.fiveTurn) {
    const size_t U = rel.corner.size(), m = rel.inputs.size();
    for (uint32_t c = 0; c < ch; ++c) {
      // Only where the float image holds the relation (applyFiveTurnNodes wrote it).
      bool holds = true;
      for (size_t q = 0; q < U && holds; ++q) {
        double x = 0;
        for (size_t k = 0; k < m; ++k) {
          const float f = image.texel(rel.inputs[k])[c];
          x += rel.cornerOf[q * m + k] * (std::isfinite(f) ? double(f) : 0.0);
        }
        holds = std::abs(x - double(image.texel(rel.corner[q])[c])) <= 1e-4;
      }
      if (!holds) continue;
      for (size_t q = 0; q < U; ++q) {
        double x = 0;
        for (size_t k = 0; k < m; ++k) x += rel.cornerOf[q * m + k] * double(codes[size_t(rel.inputs[k]) * ch + c]);
        const uint16_t code = uint16_t(std::clamp<int64_t>(std::llround(x), 0, int64_t(maxCode)));
        uint16_t& stored = codes[size_t(rel.corner[q]) * ch + c];
        changed += stored != code;
        stored = code;
      }
    }
  }
  return changed;
}

}  // namespace rectatlas::bake
