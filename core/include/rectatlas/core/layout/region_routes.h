// Paper §3.7-3.8: admissible paths inside a fenced region, by Dijkstra's algorithm.
//
// A path enters a region along an inside edge and is followed straight (in the topological sense)
// through regular inside vertices; at a singular inside vertex it forks over every other interior
// edge. With turnPenalty > 0 it may also turn at a regular inside vertex, at that extra cost: the
// authors' "desperate" routes (METHOD-NOTES), here simply more expensive ones in the same search,
// so a straight admissible route always wins over a turning one. Turning at a regular vertex is
// as consistent as turning at a singular one (the virtual turns below make both straight); it
// only costs parametrization distortion, which the cost keeps rare. It may not pass a boundary vertex (a hole inside the region is routed around) nor visit a
// vertex twice. A path ends where it reaches the fence again, or, during tracing, an inside vertex
// some motorcycle already visited; the caller decides whether that end is admissible.
//   Cost per step: kStep (a short path wins among equals) + ccPenalty per CC edge (§3.5: CC
// edges are avoided) + the straightness deviation 1 - cos(angle) between consecutive edges.
// Ends are offered in increasing cost order, so the first admissible one is the cheapest.
//   Because a path may turn at a singular vertex, the two patches beside it would see a corner or
// a concave turn there if corners were counted by faces swept: routes therefore record virtual
// slots (patches.h VirtualTurns) making every inside vertex on a route straight for both sides.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "rectatlas/core/layout/fenced_regions.h"

namespace rectatlas::core::layout {

class RegionRouter {
 public:
  static constexpr double kStep = 0.01;

  // directionTable: the unit direction of every edge computed once (the same values as computed
  // per step, faster; 24 bytes per edge).
  RegionRouter(const LayoutMesh& layoutMesh, const FencedRegions& regions, double ccPenalty,
               double turnPenalty, bool directionTable = false);

  // Runs Dijkstra in region q from halfedge first (tail on q's fence, or an inside start vertex).
  // onEnd(h) is called for each path end h (head(h) on q's fence, or visited[head(h)] valid),
  // cheapest first; returning true stops the search and keeps that path for path(). visited may be
  // null. Returns whether some end was accepted. Cost O(region size log).
  bool search(uint32_t q, HalfedgeId first, const std::vector<uint32_t>* visited,
              const std::function<bool(HalfedgeId end)>& onEnd);
  // The path to an end offered by the last search, first halfedge first.
  void path(HalfedgeId end, std::vector<uint32_t>& out) const;
  double cost(HalfedgeId end) const { return dist_[end.idx]; }

 private:
  bool simple(HalfedgeId end);
  const LayoutMesh& lm_;
  const HalfedgeMesh& m_;
  const FencedRegions& F_;
  double ccPenalty_, turnPenalty_;
  Vec3d direction(HalfedgeId h) const;
  std::vector<Vec3d> edgeDirection_;  // per edge, along its halfedge 0; empty: computed per step
  std::vector<double> dist_;
  std::vector<uint32_t> parent_, seen_, settled_, vertexMark_;
  uint32_t stamp_ = 0, vertexStamp_ = 0;
  struct Item {
    double d;
    uint32_t h;
    bool operator<(const Item& o) const { return d != o.d ? d > o.d : h > o.h; }
  };
  std::vector<Item> heap_;
};

}  // namespace rectatlas::core::layout
