// The layout a test of tests/atlas starts from: the mesh and its GMCG layout kept together on
// the heap (LayoutMesh keeps a pointer to the mesh, which must outlive the layout), the layout
// checked with validate().
#pragma once

#include <memory>

#include <gtest/gtest.h>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::test {

using core::HalfedgeMesh;
using core::LayoutOptions;
using core::LayoutResult;

struct Built {
  HalfedgeMesh mesh;
  LayoutResult layout;
};

inline std::unique_ptr<Built> layoutOf(const core::PolygonSoup& soup, const LayoutOptions& options = {}) {
  auto b = std::make_unique<Built>();
  b->mesh = HalfedgeMesh::build(soup);
  b->layout = computeLayout(b->mesh, options);
  EXPECT_EQ(b->layout.validate(), "");
  return b;
}

}  // namespace rectatlas::test
