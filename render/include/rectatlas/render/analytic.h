// The analytic reference signal on the CPU: the very function the fragment shader evaluates
// (shaders/shared.h), for known-answer tests and for baking the `analytic` map into an atlas.
#pragma once

#include <glm/glm.hpp>

#include "shared.h"

namespace rectatlas::render {

// analyticSignal(p, k) = (0.5 + 0.5 sin(k . p), ... with permuted p and phases 1, 2, 1), in [0, 1].
inline glm::vec4 analyticSignal(glm::vec3 p, glm::vec3 k) { return shader::analyticSignal(p, k); }

}  // namespace rectatlas::render
