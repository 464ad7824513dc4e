// The figures of one verification frame (issue 6 item 4; DESIGN.md "Verification of seam
// invisibility"; paper §4.3 and §5, Fig. 13): the error of the texture lookup against the analytic
// reference in a band of bandPixels around the camera's cuts and inside patches, the value jump
// across the cut line and the interior finite differences. `rectatlas verify` judges every camera
// frame with analyseFrame.
//
// Each kind's band measures only its own cuts: a patch-id boundary in the frame may be made of cuts
// of several kinds (on vox_bunny_9k two small patches meet along an x1 cut and a visible one in the
// same view), and the error next to a visible cut is not an invisible cut's. With CutSides given,
// a band pixel is kept only when the cut side nearest to it in texture space, among the sides of
// its own chart (the seam check's classified edges, bake/seam_check.h), is of one of the camera's
// kinds; the others are counted in BandFigures::bandOtherKind. Texture space is exact for this
// (no projection, no occlusion): the frame's patch attachment carries each pixel's UV.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/render/image_diff.h"
#include "rectatlas/render/renderer.h"

namespace rectatlas::render {

// The cut kinds of bake::CutKind, in its order (render/ does not depend on bake/).
enum class BandCutKind : uint8_t { kX1 = 0, kX2 = 1, kVisible = 2 };
constexpr uint32_t bandKindBit(BandCutKind k) { return 1u << uint32_t(k); }
inline constexpr uint32_t kAllBandKinds = 7;

// The cut sides of every chart in texture space, in texel-centre units of level 0 (texel (i, j)'s
// centre at (i, j), rows top first: the display mesh's UV times the atlas size minus 0.5).
class CutSides {
 public:
  CutSides(uint32_t atlasWidth, uint32_t atlasHeight) : width_(atlasWidth), height_(atlasHeight) {}
  void add(uint32_t chart, glm::vec2 a, glm::vec2 b, BandCutKind kind);
  // The side of `chart` nearest to uv (texel-centre units): its kind and distance (texels). Among
  // sides at the same distance (their common end) one of `preferred` kinds wins. False when the
  // chart has no side.
  bool nearest(uint32_t chart, glm::vec2 uv, uint32_t preferred, BandCutKind* kind, float* distance) const;
  // The frame's patch attachment (x = chart, y, z = normalized UV) in texel-centre units.
  glm::vec2 texelUv(float u, float v) const { return {u * float(width_) - 0.5f, v * float(height_) - 0.5f}; }
  size_t sideCount() const;

 private:
  struct Side {
    glm::vec2 a, b;
    BandCutKind kind;
  };
  uint32_t width_ = 0, height_ = 0;
  std::vector<std::vector<Side>> byChart_;
};

struct BandOptions {
  std::vector<uint32_t> charts;     // the camera's charts; the band is around cuts between them (empty: any)
  float bandPixels = 2.0f;
  float interiorFrom = 0.0f;        // interior: farther than max(bandPixels, interiorFrom) + 1 from every cut pixel
  const CutSides* sides = nullptr;  // null: every patch-id boundary of the charts is in the band
  uint32_t kinds = kAllBandKinds;   // with sides: band pixels whose nearest cut side is of these kinds
  // With sides, > 0: seams inside one chart count as cuts too (a patch glued to itself, whose render
  // id does not change across the seam): 4-adjacent pixels of one id more than max(uvJumpTexels,
  // 8 x the frame's median neighbour step) level-0 texels apart in texture space, both within
  // that distance of a cut side of the chart. A jump off the chart's sides is the chart seen
  // over itself (a silhouette: spot_control_mesh in 5 patches, t_node_3 at 32 px per texel, the
  // ear's edge over the head behind it): its pixels are cut pixels for the interior, not a band.
  float uvJumpTexels = 0.0f;
  uint32_t level = 0;  // the frame's MIP level: the texel phases of ChartFigures are of its texels
  // With sides: band pixels of `chart` within `radius` level-0 texels of `uv` (texel-centre units)
  // in texture space are left out, counted in BandFigures::bandCorner: the footprint of a node
  // where the bake makes no claim at MIP level l >= 1 (a T-node camera, cmd_verify.cpp; the
  // texture-space check's excludeCorners, bake/seam_check.h).
  struct Footprint {
    uint32_t chart = 0;
    glm::vec2 uv{0.0f};
    float radius = 0.0f;
  };
  std::vector<Footprint> corners;
};

// One chart's share of a frame, for the per-chart comparison (judgeCharts): its band and interior
// pixels (the masks of BandFigures restricted to the chart) and how far from a texel centre of the
// frame's level they lie (the texel phase: 0 at a centre, 0.5 on a texel edge, along u and v; the
// p99 over the pixels). The bilinear error of a smooth signal grows with that distance; at
// l >= 1 a cut runs along level-0 texel edges, where it peaks.
struct ChartFigures {
  uint32_t chart = 0;
  ErrorStats band, interior;
  glm::vec2 bandPhase{0.0f}, interiorPhase{0.0f};
};
// The band pixels of `chart` whose nearest pixel of another of the camera's charts (within the
// band) is of `other` (other == chart: beside a seam inside the chart only).
struct PairFigures {
  uint32_t chart = 0, other = 0;
  ErrorStats band;
};

struct BandFigures {
  ErrorStats band, interior, jump, interiorDifference;
  size_t bandOtherKind = 0;  // pixels within bandPixels of the charts' cuts left out: nearest cut of another kind
  size_t bandSameChart = 0;  // band pixels beside a seam inside one chart only (uvJumpTexels)
  size_t bandCorner = 0;     // band pixels left out in a node's footprint (BandOptions::corners)
  bool invisible = false;    // a band exists and band.p99 <= interior.p99 + kInvisibleTolerance
  std::vector<ChartFigures> charts;  // with sides: each of options.charts with a band or interior pixel, in that order
  std::vector<PairFigures> pairs;    // with sides: the band split by (chart, other), ordered by them
  double seconds = 0;        // not set here (the caller's timing)
};

// Error = absDifference(frame.textured, frame.analytic). Band = covered pixels of the charts within
// bandPixels of a pixel of another of the charts (distanceToCut, exact), or within bandPixels - 1
// of a pixel of a seam inside one of the charts (uvJumpTexels), filtered by kind as above;
// interior = covered pixels more than max(bandPixels, interiorFrom) + 1 pixels from every pixel
// with a 4-neighbour of another id or across a seam inside a chart (any chart: no other cut's
// spread in the reference). Jump = max over R, G, B of the textured difference of 4-adjacent pixels
// across a cut (two of the charts, or one across its own seam), both in the band; interior
// differences = the same over pairs of interior pixels of one id.
BandFigures analyseFrame(const Frame& frame, const BandOptions& options, ScalarImage* errorOut = nullptr);

// The interior reference of a frame with too few interior pixels of its own (a view that is nearly
// all band: narrow patches around a node at high magnification). Two candidates: the same camera's
// frame at the same MIP level and the next lower magnification with an interior of its own (the
// same neighbourhood of the surface, its view contains this one: kCamera), and the median of
// `pool` (the interior p99 of every frame at this magnification and level that has one: kPooled).
// The reference is the SMALLER of those that exist (kNone with neither: the frame is not gated).
// The camera's lower magnification alone was too loose: on fg_testpilot's node of 12 charts its
// interior (0.0502 at 32 px per texel) is the error inside the stretched wedges of the fan (the
// heat map is white inside the wedges and blue along the cuts; no silhouette in the view), so a
// band artefact of up to 10 codes above the run's interior (0.0073) would have passed; the band at
// the node itself is 0.0097 at 256 and 0.0045 at 1024 px per texel, within the pooled 0.0073 + 1/255.
struct InteriorReference {
  enum class Source : uint8_t { kCamera, kPooled, kNone };
  Source source = Source::kNone;
  double p99 = 0;
  uint32_t pixelsPerTexel = 0;  // the magnification of the camera's reference frame (0: none)
  double cameraP99 = -1;        // the candidates (-1: none)
  double pooledP99 = -1;
};
// cameraFrames: (pixels per texel, interior p99) of the camera's frames at this level with an interior.
InteriorReference deferredReference(uint32_t pixelsPerTexel,
                                    const std::vector<std::pair<uint32_t, double>>& cameraFrames,
                                    std::vector<double> pool);

// The per-chart verdict of a frame (issue 6; DESIGN.md "Verification of seam invisibility"): the
// band on each side of a cut against the interiors of the two charts that meet there, not of the
// whole view. The view's interior mixes patches of different texel sizes (spot_control_mesh's x1
// cut 0 at l = 2: the coarser side's band 9 codes like its own interior, the finer side's 3-5), and
// a stretched wedge of a T-node fan has a larger error of its own than the run elsewhere. The value
// on a continuous cut is one for both sides: at l >= 1 the padding is off by (aHa + bHb) / 4, the
// mean of the two sides' mid-texel errors (bake/atlas_bake.h), so the finer side's band is above
// its own interior (fandisk_quads x1_0 at 32 px per texel, level 1: chart 10's band 0.0549, its
// interior 0.0465, chart 7's 0.0550) and within the larger of the two. The reference of a band
// pixel of chart c beside chart d is max(R(c), R(d)); R(x) is x's interior in the first of the
// camera's frames at the same level, this frame first, then by decreasing magnification, that has
// at least minInteriorPixels of them and reaches x's band texel phase (reachesPhase): at 256 pixels
// per texel the view is one texel and its interior, from a quarter texel off the cut, never
// reaches the texel edge a level-0 cut runs along at l >= 1 (qf_armadillo_10k, teapot_newell_r8),
// where the error of the texel is the largest. Every candidate interior is at least one texel (or
// a quarter view) from every cut, so a defect of the cut's texels cannot raise its own reference.
// Without one, R(x) is the larger of frameReference (the frame's interior, or deferredReference
// when it has none; < 0: none) and x's bilinearErrorBound at the camera's point (the error the
// bake's own filtering can make there). A pair with neither R is not judged.
struct ChartVerdict {
  uint32_t chart = 0, other = 0;
  size_t bandPixels = 0;
  double bandP99 = 0;
  double chartP99 = -1, otherP99 = -1;          // R(chart), R(other) (-1: none)
  double chartBound = -1, otherBound = -1;      // their bilinearErrorBound (-1: none given)
  uint32_t chartPixelsPerTexel = 0, otherPixelsPerTexel = 0;  // the magnification of each chart interior (0: frameReference)
  double referenceP99 = -1;                     // max of those that exist
  bool invisible = true;                        // referenceP99 < 0: not judged
};
inline constexpr float kPhaseSlack = 0.125f;  // an eighth of a texel, half the quarter-texel gap above
// The interior's phase is within kPhaseSlack of the band's (or farther from the centre), along u and v.
inline bool reachesPhase(glm::vec2 interiorPhase, glm::vec2 bandPhase) {
  return interiorPhase.x >= bandPhase.x - kPhaseSlack && interiorPhase.y >= bandPhase.y - kPhaseSlack;
}
// cameraFrames: (pixels per texel, figures) of the camera's frames at this frame's level (this one
// among them). bounds: (chart, bilinearErrorBound of its triangles at the camera's point); a chart
// without an interior of its own is judged against the larger of frameReference and its bound.
// One verdict per pair of frame.pairs.
std::vector<ChartVerdict> judgeCharts(const BandFigures& frame, uint32_t pixelsPerTexel,
                                      const std::vector<std::pair<uint32_t, const BandFigures*>>& cameraFrames,
                                      double frameReference, size_t minInteriorPixels,
                                      const std::vector<std::pair<uint32_t, double>>& bounds = {});

// The largest error the bake's own filtering can make on one triangle for the analytic signal
// (0.5 + 0.5 sin(k . p + phase) per channel, render/analytic.h) stored at 8 bits: a and b are the
// triangle's world step of one level-0 texel along u and v (its affine map's Jacobian). Bilinear
// interpolation of f on a grid is off by at most (max |f_ss| + max |f_tt|) / 8, here
// 0.5 ((k.a)^2 + (k.b)^2) / 8 per level-0 texel step; at level l the step is 2^l a, 2^l b and the
// chain's box average of 2^l texels adds at most h^2 |f''| / 24 more; every level's 8-bit rounding
// adds half a code. The reference of a chart with no interior anywhere: fg_testpilot's T-node 4
// (vertex 830) is a fan of 14 sliver charts whose texels are 4 to 11 times longer in one world
// direction and about 2.4 times the median texel in size, so their bilinear error (up to 8.9
// codes by this bound on faces 5035 and 6345) is far above the run's pooled interior (0.0071 at
// 256 px per texel, 1.8 codes) to which the frame fell back; the band there (0.0135 at 256, 0.0295 at
// 32 on its worst pair) is that error, not the cut's, and in the heat map grows across the
// wedges towards one corner, not along the cuts.
double bilinearErrorBound(glm::vec3 k, glm::vec3 a, glm::vec3 b, uint32_t level);

}  // namespace rectatlas::render
