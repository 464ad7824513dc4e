// Band-against-interior error of a rendered frame.
#include "rectatlas/render/seam_errors.h"

namespace rectatlas::render {

SeamErrors seamErrors(const Frame& frame, float bandPixels, float interiorMinPixels) {
  const ScalarImage error = absDifference(frame.textured, frame.analytic);
  const CutMasks masks = cutMasks(frame.patch, bandPixels, interiorMinPixels);
  SeamErrors s;
  s.band = errorStats(error, masks.band);
  s.interior = errorStats(error, masks.interior);
  s.invisible = s.band.count > 0 && s.band.p99 <= s.interior.p99 + kInvisibleTolerance;
  return s;
}

}  // namespace rectatlas::render
