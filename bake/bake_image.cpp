// Seam consistency and dilation of baked images (bake_image.h; paper Fig. 13).
#include "rectatlas/bake/bake_image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "parallel_texels.h"
#include "rectatlas/bake/five_turn_nodes.h"
#include "rectatlas/core/check.h"

namespace rectatlas::bake {

namespace {

// Layered dilation: each layer is the set of unfilled texels with an allowed filled neighbour; its
// values are the mean of those neighbours (left, right, up, down order), read before the layer is
// marked filled, so the result depends on nothing but the image. Returns the number of layers.
template <typename Allowed>
uint32_t dilate(uint32_t w, uint32_t h, Image& image, std::vector<uint8_t>& filled, Allowed allowed,
                uint64_t& texels) {
  const uint32_t ch = image.channels;
  const auto neighbours = [&](uint32_t t, uint32_t out[4]) {
    uint32_t k = 0;
    const uint32_t i = t % w, j = t / w;
    if (i > 0) out[k++] = t - 1;
    if (i + 1 < w) out[k++] = t + 1;
    if (j > 0) out[k++] = t - w;
    if (j + 1 < h) out[k++] = t + w;
    return k;
  };
  std::vector<uint32_t> layer;
  for (uint32_t t = 0; t < w * h; ++t) {
    if (filled[t]) continue;
    uint32_t nb[4];
    const uint32_t k = neighbours(t, nb);
    for (uint32_t q = 0; q < k; ++q)
      if (filled[nb[q]] && allowed(t, nb[q])) {
        layer.push_back(t);
        break;
      }
  }
  std::vector<float> values;
  std::vector<uint32_t> next;
  uint32_t layers = 0;
  while (!layer.empty()) {
    ++layers;
    texels += layer.size();
    values.assign(layer.size() * ch, 0.0f);
    for (size_t l = 0; l < layer.size(); ++l) {
      uint32_t nb[4];
      const uint32_t k = neighbours(layer[l], nb);
      uint32_t count = 0;
      for (uint32_t q = 0; q < k; ++q) {
        if (!filled[nb[q]] || !allowed(layer[l], nb[q])) continue;
        const float* v = image.texel(nb[q]);
        for (uint32_t c = 0; c < ch; ++c) values[l * ch + c] += v[c];
        ++count;
      }
      RA_CHECK_GT(count, 0u);
      for (uint32_t c = 0; c < ch; ++c) values[l * ch + c] /= float(count);
    }
    for (size_t l = 0; l < layer.size(); ++l) {
      std::copy_n(values.data() + l * ch, ch, image.texel(layer[l]));
      filled[layer[l]] = 1;
    }
    next.clear();
    for (uint32_t t : layer) {
      uint32_t nb[4];
      const uint32_t k = neighbours(t, nb);
      for (uint32_t q = 0; q < k; ++q)
        if (!filled[nb[q]] && allowed(nb[q], t)) next.push_back(nb[q]);
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    layer.swap(next);
  }
  return layers;
}

thread_local const Dilator* activeDilator = nullptr;

}  // namespace

namespace {
// Node offsets (texel_grid.h NodeRelation), defined below with the code rounding helpers.
void nodeOffsets(const NodeRelation& node, size_t unit, const std::vector<double>& y, bool integer, int64_t bound,
                 std::vector<double>& out, const std::vector<int64_t>* baseCodes = nullptr);
}  // namespace

void finishTexels(const BakeAtlas& atlas, const TexelSamples& s, Image& image, const std::vector<float>* padValues,
                  const std::vector<float>* nodeValues) {
  RA_CHECK_EQ(image.width, s.width);
  RA_CHECK_EQ(image.height, s.height);
  const uint32_t n = s.width * s.height, ch = image.channels;
  for (uint32_t t = 0; t < n; ++t)
    if (s.role[t] == TexelRole::kCopy) std::copy_n(image.texel(s.source[t]), ch, image.texel(t));
  for (const TexelMidpoint& m : s.midpoints)
    for (uint32_t c = 0; c < ch; ++c)
      image.texel(m.texel)[c] = 0.5f * (image.texel(m.a)[c] + image.texel(m.b)[c]);
  if (padValues) {
    RA_CHECK_EQ(padValues->size(), 2 * s.pads.size() * ch);
    for (size_t p = 0; p < s.pads.size(); ++p) {
      if (s.padTriangle[2 * p] == kNoTriangle || s.padTriangle[2 * p + 1] == kNoTriangle) continue;
      const TexelPad& pad = s.pads[p];
      for (uint32_t c = 0; c < ch; ++c) {
        const float inA = image.texel(pad.inA)[c], inB = image.texel(pad.inB)[c];
        const float a = (*padValues)[2 * p * ch + c], b = (*padValues)[(2 * p + 1) * ch + c];
        const float delta = 0.5f * ((a - inB) + (b - inA));
        image.texel(pad.padA)[c] = inB + delta;
        image.texel(pad.padB)[c] = inA + delta;
      }
    }
  }
  if (nodeValues && !s.nodes.empty()) {
    RA_CHECK_EQ(nodeValues->size(), s.nodeTriangle.size() * ch);
    const size_t unit = s.padUnit;
    size_t first = 0;
    std::vector<double> y, out;
    for (const NodeRelation& node : s.nodes) {
      const size_t count = node.texels.size();
      bool all = true;
      for (size_t k = first; k < first + count; ++k) all = all && s.nodeTriangle[k] != kNoTriangle;
      for (uint32_t c = 0; all && c < ch; ++c) {
        y.assign(count, 0.0);
        for (size_t i = 0; i < count; ++i)
          y[i] = double((*nodeValues)[(first + i) * ch + c]) - image.texel(node.texels[i].base)[c];
        nodeOffsets(node, unit, y, false, 0, out);
        for (size_t i = 0; i < count; ++i)
          image.texel(node.texels[i].texel)[c] = float(double(image.texel(node.texels[i].base)[c]) + out[i]);
      }
      first += count;
    }
  }

  const DilationInput input = dilationInput(atlas, s);
  if (activeDilator) (*activeDilator)(input, image);
  else dilateTexels(input, image);
  // An image with no covered texel at all stays zero.
}

DilationInput dilationInput(const BakeAtlas& atlas, const TexelSamples& s) {
  const uint32_t n = s.width * s.height;
  DilationInput input;
  input.width = s.width;
  input.height = s.height;
  input.owner.assign(n, kNoPatch);
  for (uint32_t p = static_cast<uint32_t>(atlas.patches.size()); p-- > 0;) {
    const PatchRect& r = atlas.patches[p];
    for (uint32_t j = r.y; j < r.y + r.h; ++j)
      for (uint32_t i = r.x; i < r.x + r.w; ++i) input.owner[j * s.width + i] = p;  // first patch wins
  }
  input.filled.resize(n);
  for (uint32_t t = 0; t < n; ++t) input.filled[t] = s.role[t] != TexelRole::kEmpty;
  return input;
}

DilationLayers dilateTexels(const DilationInput& input, Image& image) {
  RA_CHECK_EQ(image.width, input.width);
  RA_CHECK_EQ(image.height, input.height);
  RA_CHECK_EQ(input.filled.size(), size_t(input.width) * input.height);
  RA_CHECK_EQ(input.owner.size(), input.filled.size());
  const std::vector<uint32_t>& owner = input.owner;
  std::vector<uint8_t> filled = input.filled;
  DilationLayers layers;
  layers.withinPatch = dilate(input.width, input.height, image, filled, [&](uint32_t t, uint32_t from) {
    return owner[t] != kNoPatch && owner[from] == owner[t];
  }, layers.texels);
  layers.anywhere = dilate(input.width, input.height, image, filled, [](uint32_t, uint32_t) { return true; },
                           layers.texels);
  return layers;
}

ScopedDilator::ScopedDilator(Dilator dilator) : dilator_(std::move(dilator)), previous_(activeDilator) {
  activeDilator = &dilator_;
}

ScopedDilator::~ScopedDilator() { activeDilator = previous_; }

Image bakeSurfaceFunction(const BakeAtlas& atlas, const TexelSamples& s, uint32_t channels,
                          const SurfaceFn& fn) {
  Image image(s.width, s.height, channels);
  BakeStats stats;
  detail::forEachTexel(s.bakeList, 256, {}, stats, [&](uint32_t texel, detail::TileCounters&) {
    fn(s.position[texel], s.normal[texel], image.texel(texel));
  });
  std::vector<float> padValues(s.padTriangle.size() * channels, 0.0f);
  for (size_t k = 0; k < s.padTriangle.size(); ++k)
    if (s.padTriangle[k] != kNoTriangle) fn(s.padPosition[k], s.padNormal[k], padValues.data() + k * channels);
  std::vector<float> nodeValues(s.nodeTriangle.size() * channels, 0.0f);
  for (size_t k = 0; k < s.nodeTriangle.size(); ++k)
    if (s.nodeTriangle[k] != kNoTriangle) fn(s.nodePosition[k], s.nodeNormal[k], nodeValues.data() + k * channels);
  finishTexels(atlas, s, image, &padValues, &nodeValues);
  // Nodes of five quarter turns (five_turn_nodes.h: least squares over the lookups on their cuts).
  applyFiveTurnNodes(atlas, s, image);
  return image;
}

void enforceMidpointCodes(const TexelSamples& s, uint32_t channels, std::vector<uint16_t>& codes) {
  for (const TexelMidpoint& m : s.midpoints)
    for (uint32_t c = 0; c < channels; ++c) {
      const uint32_t a = codes[size_t(m.a) * channels + c], b = codes[size_t(m.b) * channels + c];
      codes[size_t(m.texel) * channels + c] = static_cast<uint16_t>((a + b + 1) / 2);
    }
}

namespace {

// Rounds half toward zero, so that offsets within half a code of 0 stay 0 (plain copies).
int64_t roundHalfToZero(double x) { return x >= 0 ? int64_t(std::ceil(x - 0.5)) : int64_t(std::floor(x + 0.5)); }

// Integer offsets for the leaves [first, first + 4^depth) of one block whose value (mean of the
// leaves, a whole number at every inner level) is `value`: children get integers within their
// feasible ranges, nearest to their targets, summing to 4 x value; then each child recursively.
void distribute(const std::vector<double>& target, const std::vector<int64_t>& lo, const std::vector<int64_t>& hi,
                size_t first, uint32_t depth, int64_t value, std::vector<int64_t>& out) {
  if (depth == 0) {
    out[first] = value;
    return;
  }
  const size_t size = size_t(1) << (2 * (depth - 1));
  // Feasible range and target of each child (mean of its leaves; range [ceil(sum lo / 4^d), ...]).
  std::array<int64_t, 4> a{}, b{}, c{};
  std::array<double, 4> t{};
  for (int k = 0; k < 4; ++k) {
    const size_t f = first + k * size;
    // The feasible range of a block of 4^d leaves, by levels (exact for nested sums of 4).
    std::vector<int64_t> l(lo.begin() + long(f), lo.begin() + long(f + size)), h(hi.begin() + long(f), hi.begin() + long(f + size));
    while (l.size() > 1) {
      std::vector<int64_t> l2, h2;
      for (size_t q = 0; q < l.size(); q += 4) {
        const int64_t sl = l[q] + l[q + 1] + l[q + 2] + l[q + 3], sh = h[q] + h[q + 1] + h[q + 2] + h[q + 3];
        l2.push_back(sl >= 0 ? (sl + 3) / 4 : -((-sl) / 4));  // ceil(sl / 4)
        h2.push_back(sh >= 0 ? sh / 4 : -((-sh + 3) / 4));    // floor(sh / 4)
      }
      l.swap(l2), h.swap(h2);
    }
    a[size_t(k)] = l[0], b[size_t(k)] = h[0];
    double sum = 0;
    for (size_t q = f; q < f + size; ++q) sum += target[q];
    t[size_t(k)] = sum / double(size);
    c[size_t(k)] = std::clamp(roundHalfToZero(t[size_t(k)]), a[size_t(k)], b[size_t(k)]);
  }
  int64_t sum = c[0] + c[1] + c[2] + c[3];
  while (sum != 4 * value) {  // feasible: 4 value lies in [sum a, sum b]
    int best = -1;
    for (int k = 0; k < 4; ++k) {
      const size_t u = size_t(k);
      if (sum < 4 * value ? c[u] >= b[u] : c[u] <= a[u]) continue;
      const double gain = sum < 4 * value ? t[u] - double(c[u]) : double(c[u]) - t[u];
      if (best < 0 || gain > (sum < 4 * value ? t[size_t(best)] - double(c[size_t(best)]) : double(c[size_t(best)]) - t[size_t(best)]))
        best = k;
    }
    RA_CHECK_GE(best, 0);
    c[size_t(best)] += sum < 4 * value ? 1 : -1;
    sum += sum < 4 * value ? 1 : -1;
  }
  for (int k = 0; k < 4; ++k) distribute(target, lo, hi, first + k * size, depth - 1, c[size_t(k)], out);
}

// distribute over the whole block of target.size() = 4^depth leaves, its root value the mean of
// the targets rounded half toward zero, within the range the leaves' bounds allow: a level's
// block takes whole values from the ceiling of its children's lower bounds' sum / 4 to the floor
// of their upper bounds' sum / 4 (level l needs no constraint on the root).
void distributeBlock(const std::vector<double>& unclamped, const std::vector<int64_t>& lo,
                     const std::vector<int64_t>& hi, uint32_t depth, std::vector<int64_t>& out) {
  // Leaves that cannot reach their targets (a pad whose code would leave 0 .. maxCode): their
  // excess E (the unclamped mean minus the clamped one) is either lost by the root, an error E at
  // the level of the root, or pushed onto the n leaves with room, 4 E / n each at level 0. A
  // lookup on the cut weighs either half, so the root takes the share n / (n + 4) of E that makes
  // the two errors equal. Taking all of it (the unclamped mean) put qf_demosthenes_6k's cut 56 at
  // l = 2 (level-0 layer-1 pads of up to 262 codes against 255) 6 codes off on its level-0 layer-0
  // pads, 3 codes at the cut (band p99 0.0129 against 0.0062); none of it, 1.9 codes at level 1.
  std::vector<double> target(unclamped);
  for (size_t q = 0; q < target.size(); ++q) target[q] = std::clamp(target[q], double(lo[q]), double(hi[q]));
  double clampedMean = 0, unclampedMean = 0;
  for (size_t q = 0; q < target.size(); ++q) clampedMean += target[q], unclampedMean += unclamped[q];
  clampedMean /= double(target.size()), unclampedMean /= double(target.size());
  const double excess = unclampedMean - clampedMean;
  size_t room = 0;
  for (size_t q = 0; q < target.size(); ++q) room += excess > 0 ? target[q] < double(hi[q]) : target[q] > double(lo[q]);
  const double rootMean = clampedMean + excess * double(room) / double(room + 4);
  std::vector<int64_t> l(lo), h(hi);
  while (l.size() > 1) {
    std::vector<int64_t> l2, h2;
    for (size_t q = 0; q < l.size(); q += 4) {
      const int64_t sl = l[q] + l[q + 1] + l[q + 2] + l[q + 3], sh = h[q] + h[q + 1] + h[q + 2] + h[q + 3];
      l2.push_back(sl >= 0 ? (sl + 3) / 4 : -((-sl) / 4));
      h2.push_back(sh >= 0 ? sh / 4 : -((-sh + 3) / 4));
    }
    l.swap(l2), h.swap(h2);
  }
  distribute(target, lo, hi, 0, depth, std::clamp(roundHalfToZero(rootMean), l[0], h[0]), out);
}

}  // namespace

void enforcePadCodes(const TexelSamples& s, const Image& image, uint32_t maxCode, std::vector<uint16_t>& codes) {
  if (s.pads.empty() || s.padUnit == 0) return;
  RA_CHECK_EQ(s.pads.size() % s.padUnit, size_t(0));
  const uint32_t ch = image.channels;
  uint32_t depth = 0;
  while ((1u << (2 * depth)) < s.padUnit) ++depth;
  const auto value = [&](uint32_t texel, uint32_t c) {
    const float v = image.texel(texel)[c];
    return std::isfinite(v) ? double(v) : 0.0;  // unclamped: the codes' range is the bounds' job
  };
  std::vector<double> target(s.padUnit);
  std::vector<int64_t> lo(s.padUnit), hi(s.padUnit), out(s.padUnit);
  for (size_t first = 0; first < s.pads.size(); first += s.padUnit)
    for (uint32_t c = 0; c < ch; ++c) {
      bool holds = true;
      for (size_t i = 0; i < s.padUnit && holds; ++i) {
        const TexelPad& p = s.pads[first + i];
        holds = std::abs((value(p.padA, c) - value(p.inB, c)) - (value(p.padB, c) - value(p.inA, c))) <= 1e-5;
      }
      if (!holds) continue;
      for (size_t i = 0; i < s.padUnit; ++i) {
        const TexelPad& p = s.pads[first + i];
        const int64_t inA = codes[size_t(p.inA) * ch + c], inB = codes[size_t(p.inB) * ch + c];
        target[i] = 0.5 * ((value(p.padA, c) * maxCode - double(inB)) + (value(p.padB, c) * maxCode - double(inA)));
        lo[i] = -std::min(inA, inB);
        hi[i] = int64_t(maxCode) - std::max(inA, inB);
      }
      // The unit's own value: any whole number in its feasible range.
      distributeBlock(target, lo, hi, depth, out);
      for (size_t i = 0; i < s.padUnit; ++i) {
        const TexelPad& p = s.pads[first + i];
        const int64_t inA = codes[size_t(p.inA) * ch + c], inB = codes[size_t(p.inB) * ch + c];
        codes[size_t(p.padA) * ch + c] = uint16_t(inB + out[i]);
        codes[size_t(p.padB) * ch + c] = uint16_t(inA + out[i]);
      }
    }
}

namespace {

// distribute() with the first child of every block on the leaf-0 chain forced: prefix[d] is the
// mean of the block of the first 4^d leaves (whole numbers, prefix[depth] = value).
void distributeForced(const std::vector<double>& target, const std::vector<int64_t>& lo, const std::vector<int64_t>& hi,
                      uint32_t depth, const std::vector<int64_t>& prefix, std::vector<int64_t>& out) {
  if (depth == 0) {
    out[0] = prefix[0];
    return;
  }
  const size_t size = size_t(1) << (2 * (depth - 1));
  std::array<int64_t, 4> c{};
  std::array<double, 4> t{};
  c[0] = prefix[depth - 1];
  for (size_t k = 1; k < 4; ++k) {
    double sum = 0;
    for (size_t q = k * size; q < (k + 1) * size; ++q) sum += target[q];
    t[k] = sum / double(size);
    c[k] = roundHalfToZero(t[k]);
  }
  const int64_t want = 4 * prefix[depth];
  int64_t sum = c[0] + c[1] + c[2] + c[3];
  while (sum != want) {  // loose bounds: always feasible
    size_t best = 1;
    for (size_t k = 2; k < 4; ++k) {
      const double gk = sum < want ? t[k] - double(c[k]) : double(c[k]) - t[k];
      const double gb = sum < want ? t[best] - double(c[best]) : double(c[best]) - t[best];
      if (gk > gb) best = k;
    }
    c[best] += sum < want ? 1 : -1;
    sum += sum < want ? 1 : -1;
  }
  std::vector<int64_t> first(out.begin(), out.begin() + long(size));
  distributeForced(std::vector<double>(target.begin(), target.begin() + long(size)), lo, hi, depth - 1, prefix, first);
  std::copy(first.begin(), first.end(), out.begin());
  for (size_t k = 1; k < 4; ++k) distribute(target, lo, hi, k * size, depth - 1, c[k], out);
}

// Node offsets (atlas_bake.h "Padding at nodes"): y and out are slots x unit (slot-major), the
// targets and the result. Pointwise slots (their coefficient row one field with 1: the pad pairs
// of the node's end units) take their field, the mean of its pointwise slots' targets; corner
// squares (summed slots) keep their targets adjusted on the nested leaf blocks 4^j (j = 0 .. l-1)
// so that those blocks' sums are the relation's combination of the fields' (the only sums a
// lookup on a cut reads there); fields no pointwise slot takes are fitted to the corners' block
// sums by least squares. integer: fields hierarchically whole (distribute) and corner squares
// likewise with the forced block sums (distributeForced), within +-bound.
void nodeOffsets(const NodeRelation& node, size_t unit, const std::vector<double>& y, bool integer, int64_t bound,
                 std::vector<double>& out, const std::vector<int64_t>* baseCodes) {
  const size_t F = node.fields, n = node.slots;
  uint32_t depth = 0;
  while ((size_t(1) << (2 * depth)) < unit) ++depth;
  const auto coef = [&](size_t k, size_t f) { return double(node.coefficients[k * F + f]); };
  const auto isPointwise = [&](size_t k) { return node.summed.empty() || !node.summed[k]; };
  std::vector<std::vector<double>> field(F, std::vector<double>(unit, 0.0));
  std::vector<uint8_t> padField(F, 0);
  const std::vector<int64_t> lo(unit, -bound), hi(unit, bound);
  std::vector<int64_t> whole(unit), fieldLo(unit), fieldHi(unit);
  // Integer fields within [fieldLo, fieldHi] per leaf (distribute: block sums multiples of 4^j).
  const auto roundField = [&](std::vector<double>& f) {
    if (!integer) return;
    distributeBlock(f, fieldLo, fieldHi, depth, whole);
    for (size_t q = 0; q < unit; ++q) f[q] = double(whole[q]);
  };
  for (size_t f = 0; f < F; ++f) {
    uint32_t count = 0;
    for (size_t k = 0; k < n; ++k) {
      if (!isPointwise(k) || coef(k, f) != 1) continue;
      ++count;
      for (size_t q = 0; q < unit; ++q) field[f][q] += y[k * unit + q];
    }
    if (count == 0) continue;
    padField[f] = 1;
    for (double& v : field[f]) v /= count;
    // Pads keep their codes in range (as enforcePadCodes): the field within every pad's bounds.
    std::fill(fieldLo.begin(), fieldLo.end(), -bound), std::fill(fieldHi.begin(), fieldHi.end(), bound);
    for (size_t k = 0; baseCodes && k < n; ++k)
      if (isPointwise(k) && coef(k, f) == 1)
        for (size_t q = 0; q < unit; ++q) {
          fieldLo[q] = std::max(fieldLo[q], -(*baseCodes)[k * unit + q]);
          fieldHi[q] = std::min(fieldHi[q], bound - (*baseCodes)[k * unit + q]);
        }
    roundField(field[f]);
  }
  // Ring r of the nested blocks: leaves [4^(r-1), 4^r) (ring 0: leaf 0).
  const auto ringOf = [](size_t q) {
    size_t r = 0;
    while ((size_t(1) << (2 * r)) <= q) ++r;
    return r;
  };
  const size_t rings = depth + 1;
  std::vector<size_t> ringSize(rings, 0);
  for (size_t q = 0; q < unit; ++q) ++ringSize[ringOf(q)];
  for (size_t f = 0; f < F; ++f) {
    if (padField[f]) continue;
    // Least squares on ring sums over the summed slots, spread evenly in each ring.
    std::vector<double> num(rings, 0.0);
    double den = 0;
    for (size_t k = 0; k < n; ++k) {
      if (isPointwise(k) || coef(k, f) == 0) continue;
      den += coef(k, f) * coef(k, f);
      for (size_t q = 0; q < unit; ++q) {
        double rest = y[k * unit + q];
        for (size_t g = 0; g < F; ++g)
          if (g != f && padField[g]) rest -= coef(k, g) * field[g][q];
        num[ringOf(q)] += coef(k, f) * rest;
      }
    }
    for (size_t q = 0; q < unit; ++q) field[f][q] = den > 0 ? num[ringOf(q)] / den / double(ringSize[ringOf(q)]) : 0.0;
    std::fill(fieldLo.begin(), fieldLo.end(), -bound), std::fill(fieldHi.begin(), fieldHi.end(), bound);
    roundField(field[f]);
  }
  out.assign(n * unit, 0.0);
  std::vector<double> relation(unit), target(unit);
  std::vector<int64_t> prefix(rings);
  for (size_t k = 0; k < n; ++k) {
    for (size_t q = 0; q < unit; ++q) {
      relation[q] = 0;
      for (size_t f = 0; f < F; ++f) relation[q] += coef(k, f) * field[f][q];
    }
    if (isPointwise(k)) {
      std::copy(relation.begin(), relation.end(), out.begin() + long(k * unit));
      continue;
    }
    std::vector<double> ringWant(rings, 0.0), ringHave(rings, 0.0);
    for (size_t q = 0; q < unit; ++q) ringWant[ringOf(q)] += relation[q], ringHave[ringOf(q)] += y[k * unit + q];
    for (size_t q = 0; q < unit; ++q) {
      const size_t r = ringOf(q);
      target[q] = y[k * unit + q] + (ringWant[r] - ringHave[r]) / double(ringSize[r]);
    }
    if (integer) {
      double acc = 0;
      for (size_t r = 0; r < rings; ++r) {
        acc += ringWant[r];
        prefix[r] = int64_t(std::llround(acc / double(size_t(1) << (2 * r))));
      }
      distributeForced(target, lo, hi, depth, prefix, whole);
      for (size_t q = 0; q < unit; ++q) out[k * unit + q] = double(whole[q]);
    } else {
      std::copy(target.begin(), target.end(), out.begin() + long(k * unit));
    }
  }
}

}  // namespace

uint32_t enforceNodeCodes(const TexelSamples& s, const Image& image, uint32_t maxCode, std::vector<uint16_t>& codes) {
  if (s.nodes.empty() || s.padUnit == 0) return 0;
  const uint32_t ch = image.channels;
  const size_t unit = s.padUnit;
  const auto value = [&](uint32_t texel, uint32_t c) {
    const float v = image.texel(texel)[c];
    return std::isfinite(v) ? double(v) : 0.0;
  };
  uint32_t fallbacks = 0;
  std::vector<double> y, out;
  for (const NodeRelation& node : s.nodes) {
    const size_t count = node.texels.size();
    for (uint32_t c = 0; c < ch; ++c) {
      // Does the float image satisfy the relation (finishTexels wrote it, or plain copies)?
      y.assign(count, 0.0);
      for (size_t i = 0; i < count; ++i) y[i] = value(node.texels[i].texel, c) - value(node.texels[i].base, c);
      nodeOffsets(node, unit, y, false, 0, out);
      bool holds = true;
      for (size_t i = 0; i < count && holds; ++i) holds = std::abs(out[i] - y[i]) <= 1e-5;
      if (!holds) continue;
      std::vector<int64_t> baseCodes(count);
      for (size_t i = 0; i < count; ++i) {
        baseCodes[i] = codes[size_t(node.texels[i].base) * ch + c];
        y[i] = value(node.texels[i].texel, c) * maxCode - double(baseCodes[i]);
      }
      // Codes out of 0 .. maxCode: the targets scaled towards plain copies (by 7/8, up to 15
      // times), then plain copies (every field 0); each try counted.
      bool inRange = false;
      const std::vector<double> y0 = y;
      for (int attempt = 0; attempt < 17 && !inRange; ++attempt) {
        if (attempt > 0) {
          ++fallbacks;
          const double scale = attempt < 16 ? std::pow(0.875, attempt) : 0.0;
          for (size_t i = 0; i < count; ++i) y[i] = y0[i] * scale;
        }
        nodeOffsets(node, unit, y, true, int64_t(maxCode), out, &baseCodes);
        inRange = true;
        for (size_t i = 0; i < count; ++i) {
          const double code = double(codes[size_t(node.texels[i].base) * ch + c]) + out[i];
          inRange = inRange && code >= 0 && code <= double(maxCode);
        }
      }
      RA_CHECK(inRange);
      for (size_t i = 0; i < count; ++i) {
        const NodeTexel& t = node.texels[i];
        codes[size_t(t.texel) * ch + c] = uint16_t(codes[size_t(t.base) * ch + c] + int64_t(out[i]));
      }
    }
  }
  return fallbacks;
}

}  // namespace rectatlas::bake
