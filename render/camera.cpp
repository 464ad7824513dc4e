// Camera matrices to Vulkan clip space.
#include "rectatlas/render/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace rectatlas::render {

glm::mat4 perspectiveViewProjection(const Camera& camera, float aspect, float nearPlane, float farPlane) {
  glm::mat4 projection = glm::perspectiveRH_ZO(glm::radians(camera.fovyDegrees), aspect, nearPlane, farPlane);
  projection[1][1] *= -1.0f;  // Vulkan's y points down
  return projection * glm::lookAtRH(camera.eye, camera.target, camera.up);
}

glm::mat4 orthographicViewProjection(float left, float right, float bottom, float top, float nearPlane,
                                     float farPlane) {
  glm::mat4 projection = glm::orthoRH_ZO(left, right, bottom, top, nearPlane, farPlane);
  projection[1][1] *= -1.0f;
  projection[3][1] *= -1.0f;
  return projection;
}

Camera frameBoundingBox(glm::vec3 lo, glm::vec3 hi, float fovyDegrees) {
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-6f);
  const float half = glm::radians(fovyDegrees) * 0.5f;
  const float distance = radius / std::sin(half);
  const float turn = glm::radians(30.0f), tilt = glm::radians(20.0f);
  Camera camera;
  camera.fovyDegrees = fovyDegrees;
  camera.target = centre;
  camera.eye = centre + distance * glm::vec3(std::cos(tilt) * std::sin(turn), std::sin(tilt),
                                             std::cos(tilt) * std::cos(turn));
  camera.up = {0.0f, 1.0f, 0.0f};
  return camera;
}

void clipPlanesFor(const Camera& camera, glm::vec3 lo, glm::vec3 hi, float* nearPlane, float* farPlane) {
  const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
  float nearest = 1e30f, farthest = -1e30f;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y, (corner & 4) ? hi.z : lo.z);
    const float d = glm::dot(p - camera.eye, forward);
    nearest = std::min(nearest, d), farthest = std::max(farthest, d);
  }
  // Margin from the box diagonal, not the depth range: a flat box seen face-on has no depth range.
  const float margin = 0.05f * std::max(glm::length(hi - lo), 1e-6f);
  *farPlane = farthest + margin;
  *nearPlane = std::max(nearest - margin, *farPlane * 1e-4f);
}

}  // namespace rectatlas::render
