// Cameras for the mesh pass: matrices to Vulkan clip space (x right, y DOWN, depth 0..1), so that
// world "up" is up in the image (row 0 at the top).
#pragma once

#include <glm/glm.hpp>

namespace rectatlas::render {

struct Camera {
  glm::vec3 eye{0.0f, 0.0f, 1.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovyDegrees = 45.0f;  // vertical field of view
};

// Perspective view-projection; near and far in world units along the view direction (> 0).
glm::mat4 perspectiveViewProjection(const Camera& camera, float aspect, float nearPlane, float farPlane);

// Orthographic projection of the box [left, right] x [bottom, top] (world x right, y up) looking
// down -z, with z in [-far, -near] mapped to depth 0..1: pixel (i, j) of a W x H target sees
// x = left + (i + 0.5) / W * (right - left), y = top - (j + 0.5) / H * (top - bottom).
glm::mat4 orthographicViewProjection(float left, float right, float bottom, float top, float nearPlane,
                                     float farPlane);

// A three-quarter view of the box: looking at its centre from the +z side turned 30 degrees
// towards +x and 20 degrees up, at the distance where the bounding sphere fills the vertical
// field of view. y is up.
Camera frameBoundingBox(glm::vec3 lo, glm::vec3 hi, float fovyDegrees = 40.0f);
// Near and far planes that enclose the bounding box seen from camera.eye.
void clipPlanesFor(const Camera& camera, glm::vec3 lo, glm::vec3 hi, float* nearPlane, float* farPlane);

}  // namespace rectatlas::render
