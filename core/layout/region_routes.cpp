// Paper §3.7-3.8: Dijkstra over the admissible paths inside a fenced region (see the header).
#include "rectatlas/core/layout/region_routes.h"

#include <algorithm>

namespace rectatlas::core::layout {

namespace {

HalfedgeId straight(const HalfedgeMesh& m, HalfedgeId h) {
  HalfedgeId g = HalfedgeMesh::twin(h);
  g = HalfedgeMesh::twin(m.prev(g));
  return HalfedgeMesh::twin(m.prev(g));
}

Vec3d direction(const HalfedgeMesh& m, HalfedgeId h) {
  const Vec3d d = m.position(m.head(h)) - m.position(m.tail(h));
  const double n = norm(d);
  return n > 0 ? d * (1.0 / n) : d;
}

}  // namespace

RegionRouter::RegionRouter(const LayoutMesh& lm, const FencedRegions& F, double ccPenalty,
                           double turnPenalty, bool directionTable)
    : lm_(lm), m_(lm.mesh()), F_(F), ccPenalty_(ccPenalty), turnPenalty_(turnPenalty) {
  if (directionTable) {
    // a - b is exactly -(b - a) in floating point: the twin's direction is the exact negation.
    edgeDirection_.resize(m_.edgeCount());
    for (uint32_t e = 0; e < m_.edgeCount(); ++e)
      edgeDirection_[e] = layout::direction(m_, HalfedgeMesh::halfedge(EdgeId(e)));
  }
  dist_.assign(m_.halfedgeCount(), 0);
  parent_.assign(m_.halfedgeCount(), kInvalidIndex);
  seen_.assign(m_.halfedgeCount(), 0);
  settled_.assign(m_.halfedgeCount(), 0);
  vertexMark_.assign(m_.vertexCount(), 0);
}

Vec3d RegionRouter::direction(HalfedgeId h) const {
  if (edgeDirection_.empty()) return layout::direction(m_, h);
  const Vec3d& d = edgeDirection_[h.idx >> 1];
  return h.idx & 1 ? Vec3d{-d.x, -d.y, -d.z} : d;
}

bool RegionRouter::simple(HalfedgeId end) {
  ++vertexStamp_;
  for (uint32_t h = end.idx; h != kInvalidIndex; h = parent_[h]) {
    const uint32_t x = m_.head(HalfedgeId(h)).idx;
    if (vertexMark_[x] == vertexStamp_) return false;
    vertexMark_[x] = vertexStamp_;
    if (parent_[h] == kInvalidIndex) {
      const uint32_t t = m_.tail(HalfedgeId(h)).idx;
      if (vertexMark_[t] == vertexStamp_) return false;
    }
  }
  return true;
}

void RegionRouter::path(HalfedgeId end, std::vector<uint32_t>& out) const {
  out.clear();
  for (uint32_t h = end.idx; h != kInvalidIndex; h = parent_[h]) out.push_back(h);
  std::reverse(out.begin(), out.end());
}

bool RegionRouter::search(uint32_t q, HalfedgeId first, const std::vector<uint32_t>* visited,
                          const std::function<bool(HalfedgeId)>& onEnd) {
  ++stamp_;
  heap_.clear();
  auto stepCost = [&](HalfedgeId from, HalfedgeId to) {
    double c = kStep + ccPenalty_ * lm_.isCC(HalfedgeMesh::edge(to));
    if (from.valid()) c += 1 - dot(direction(from), direction(to));
    return c;
  };
  auto relax = [&](HalfedgeId from, HalfedgeId to, double d) {
    if (settled_[to.idx] == stamp_) return;
    if (seen_[to.idx] == stamp_ && dist_[to.idx] <= d) return;
    seen_[to.idx] = stamp_;
    dist_[to.idx] = d;
    parent_[to.idx] = from.idx;
    heap_.push_back({d, to.idx});
    std::push_heap(heap_.begin(), heap_.end());
  };
  relax(HalfedgeId(), first, stepCost(HalfedgeId(), first));
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end());
    const Item it = heap_.back();
    heap_.pop_back();
    const HalfedgeId h(it.h);
    if (settled_[h.idx] == stamp_) continue;
    settled_[h.idx] = stamp_;
    const VertexId x = m_.head(h);
    const bool inside = F_.vertexRegion[x.idx] == q;
    if (!inside || (visited && (*visited)[x.idx] != kInvalidIndex)) {
      if (simple(h) && onEnd(h)) return true;
      continue;
    }
    if (m_.isBoundary(x)) continue;
    if (F_.vertexSingular[x.idx]) {
      const HalfedgeId back = HalfedgeMesh::twin(h);
      m_.forEachOutgoing(x, [&](HalfedgeId o) {
        if (o != back && !m_.isBoundary(HalfedgeMesh::edge(o))) relax(h, o, it.d + stepCost(h, o));
      });
    } else {
      const HalfedgeId o = straight(m_, h);
      relax(h, o, it.d + stepCost(h, o));
      if (turnPenalty_ > 0) {
        const HalfedgeId back = HalfedgeMesh::twin(h);
        m_.forEachOutgoing(x, [&](HalfedgeId t) {
          if (t != back && t != o && !m_.isBoundary(HalfedgeMesh::edge(t)))
            relax(h, t, it.d + turnPenalty_ + stepCost(h, t));
        });
      }
    }
  }
  return false;
}

}  // namespace rectatlas::core::layout
