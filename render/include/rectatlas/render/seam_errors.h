// The rendered seam criterion of DESIGN.md ("Verification of seam invisibility", 2.): the error of
// the texture lookup against the analytic reference, in a band of bandPixels around cuts and in
// the interior of patches. A cut is invisible when band p99 <= interior p99 + 1/255.
#pragma once

#include "rectatlas/render/image_diff.h"
#include "rectatlas/render/renderer.h"

namespace rectatlas::render {

inline constexpr double kInvisibleTolerance = 1.0 / 255.0;

struct SeamErrors {
  ErrorStats band;      // covered pixels within bandPixels of a pixel with another patch id
  ErrorStats interior;  // covered pixels farther than max(bandPixels, interiorMinPixels)
  bool invisible = false;  // band.p99 <= interior.p99 + kInvisibleTolerance (and a band exists)
};

// Errors = absDifference(frame.textured, frame.analytic), masks = cutMasks(frame.patch, ...);
// interiorMinPixels: pass the camera's pixels per texel (see cutMasks).
SeamErrors seamErrors(const Frame& frame, float bandPixels = 2.0f, float interiorMinPixels = 0.0f);

}  // namespace rectatlas::render
