// Paper §3.3 and §3.6: fenced regions, their validity and valence, initialization, merging by
// expansion and shrinking back (see the header for the rules).
#include "rectatlas/core/layout/fenced_regions.h"

#include <algorithm>
#include <queue>

#include "rectatlas/core/check.h"

namespace rectatlas::core::layout {

namespace {

// Area of a polygon face (fan from its first corner; exact for planar convex faces).
double faceArea(const HalfedgeMesh& m, FaceId f) {
  const HalfedgeId h0 = m.halfedge(f);
  const Vec3d p0 = m.position(m.tail(h0));
  Vec3d sum;
  HalfedgeId h = m.next(h0);
  while (m.head(h) != m.tail(h0)) {
    sum += cross(m.position(m.tail(h)) - p0, m.position(m.head(h)) - p0);
    h = m.next(h);
  }
  return 0.5 * norm(sum);
}

Vec3d faceCentroid(const HalfedgeMesh& m, FaceId f) {
  Vec3d c;
  m.forEachHalfedge(f, [&](HalfedgeId h) { c += m.position(m.tail(h)); });
  return c * (1.0 / m.degree(f));
}

double distance2(const Vec3d& a, const Vec3d& b) { return dot(a - b, a - b); }

// Shrinking back (§3.6) of `faces`: faces are removed one at a time, farthest from `start`
// first, while the region stays valid with the same valence and singular vertices inside; passes
// repeat until none goes. Returns the number removed (faces is updated).
uint32_t shrinkFaces(const HalfedgeMesh& m, RegionAnalyzer& analyzer, const Vec3d& start,
                     std::vector<uint32_t>& faces) {
  const RegionShape& sh0 = analyzer.analyze(faces);
  RA_CHECK(sh0.valid());
  const uint32_t singularWant = sh0.singularInside;
  const int32_t valenceWant = sh0.valence;
  std::vector<std::pair<double, uint32_t>> order;
  std::vector<uint32_t> trial;
  uint32_t removed = 0;
  bool changed = true;
  while (changed) {
    changed = false;
    order.clear();
    for (uint32_t f : faces) order.push_back({-distance2(faceCentroid(m, FaceId(f)), start), f});
    std::sort(order.begin(), order.end());
    for (const auto& [negD, f] : order) {
      (void)negD;
      trial.clear();
      for (uint32_t g : faces)
        if (g != f) trial.push_back(g);
      if (trial.empty()) continue;
      const RegionShape& sh = analyzer.analyze(trial);
      if (!sh.valid() || sh.valence != valenceWant || sh.singularInside != singularWant) continue;
      faces.swap(trial);
      ++removed;
      changed = true;
    }
  }
  return removed;
}

// A region while identification runs.
struct Work {
  std::vector<uint32_t> faces;
  std::vector<uint32_t> members;  // singular vertices whose one-ring seeded it
  std::vector<uint32_t> validFaces;  // at initialization or the last merge (valid)
  Vec3d start;
  double area = 0;
  int32_t valence = 0;
  bool alive = true, grows = false;
};

}  // namespace

std::vector<uint8_t> singularVertices(const HalfedgeMesh& m) {
  std::vector<uint8_t> s(m.vertexCount(), 0);
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    if (m.isIsolated(VertexId(v))) continue;
    s[v] = m.valence(VertexId(v)) != (m.isBoundary(VertexId(v)) ? 3u : 4u);
  }
  return s;
}

uint32_t FencedRegions::loopOut(const HalfedgeMesh& m, uint32_t r, VertexId w) const {
  uint32_t found = kInvalidIndex;
  m.forEachOutgoing(w, [&](HalfedgeId o) {
    const uint32_t p = halfedgeLoop[o.idx];
    if (p != kInvalidIndex && p >= regions[r].firstLoop && p < regions[r].firstLoop + regions[r].loopCount)
      found = p;
  });
  return found;
}

void FencedRegions::recount() {
  report.regular = report.irregular = report.degenerate = 0;
  for (const FencedRegion& r : regions) {
    report.regular += r.kind == RegionKind::Regular;
    report.irregular += r.kind == RegionKind::Irregular;
    report.degenerate += r.kind == RegionKind::Degenerate;
  }
}

RegionAnalyzer::RegionAnalyzer(const HalfedgeMesh& mesh, const std::vector<uint8_t>& singular)
    : m_(mesh), singular_(singular) {
  faceMark_.assign(m_.faceCount(), 0);
  faceSeen_.assign(m_.faceCount(), 0);
  vertexMark_.assign(m_.vertexCount(), 0);
  halfedgeMark_.assign(m_.halfedgeCount(), 0);
}

bool RegionAnalyzer::regionBoundary(HalfedgeId h) const {
  const FaceId f = m_.face(h);
  if (!f.valid() || faceMark_[f.idx] != stamp_) return false;
  const FaceId g = m_.face(HalfedgeMesh::twin(h));
  return !g.valid() || faceMark_[g.idx] != stamp_;
}

const RegionShape& RegionAnalyzer::analyze(const uint32_t* faces, uint32_t count) {
  ++stamp_;
  RegionShape& s = shape_;
  s.problem = RegionProblem::None;
  s.valence = 0;
  s.loop.clear(), s.turn.clear(), s.orientation.clear(), s.blockers.clear();
  s.innerLoopSeeds.clear();
  s.singularInside = 0;
  if (count == 0) {
    s.problem = RegionProblem::NoFence;
    return s;
  }
  for (uint32_t i = 0; i < count; ++i) faceMark_[faces[i]] = stamp_;
  // Edge-connected?
  stack_.assign(1, faces[0]);
  faceSeen_[faces[0]] = stamp_;
  uint32_t reached = 0;
  while (!stack_.empty()) {
    const uint32_t f = stack_.back();
    stack_.pop_back();
    ++reached;
    m_.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
      const FaceId n = m_.face(HalfedgeMesh::twin(h));
      if (n.valid() && faceMark_[n.idx] == stamp_ && faceSeen_[n.idx] != stamp_) {
        faceSeen_[n.idx] = stamp_;
        stack_.push_back(n.idx);
      }
    });
  }
  if (reached != count) {
    s.problem = RegionProblem::Disconnected;
    return s;
  }
  // Loops. The fence loop is kept in s.loop; others are holes or (a problem) more fences.
  uint32_t fenceLoops = 0;
  for (uint32_t i = 0; i < count; ++i) {
    m_.forEachHalfedge(FaceId(faces[i]), [&](HalfedgeId h0) {
      if (halfedgeMark_[h0.idx] == stamp_ || !regionBoundary(h0)) return;
      loop_.clear();
      sweep_.clear();
      bool fence = false;
      HalfedgeId h = h0;
      do {
        halfedgeMark_[h.idx] = stamp_;
        loop_.push_back(h.idx);
        fence |= !m_.isBoundary(HalfedgeMesh::twin(h));
        HalfedgeId g = m_.next(h);
        uint32_t swept = 1;
        while (!regionBoundary(g)) {
          g = m_.next(HalfedgeMesh::twin(g));
          ++swept;
        }
        sweep_.push_back(swept);
        h = g;
      } while (h != h0);
      if (!fence) return;  // a hole inside the region
      if (++fenceLoops > 1) {
        s.innerLoopSeeds.push_back(h0.idx);
        return;
      }
      s.loop = loop_;
      s.turn.resize(loop_.size());
      for (size_t k = 0; k < loop_.size(); ++k) s.turn[k] = static_cast<int8_t>(2 - int(sweep_[k]));
    });
  }
  if (fenceLoops == 0) {
    s.problem = RegionProblem::NoFence;
    return s;
  }
  if (fenceLoops > 1) {
    // The first loop found may be an inner one: report every fence loop as a seed.
    s.innerLoopSeeds.push_back(s.loop[0]);
    s.problem = RegionProblem::Annulus;
    return s;
  }
  const uint32_t n = static_cast<uint32_t>(s.loop.size());
  s.orientation.resize(n);
  int32_t o = 0;
  for (uint32_t k = 0; k < n; ++k) {
    const HalfedgeId h(s.loop[k]), g(s.loop[(k + 1) % n]);
    s.orientation[k] = o;
    const VertexId w = m_.head(h);
    const bool inside = m_.isBoundary(HalfedgeMesh::twin(h)) && m_.isBoundary(HalfedgeMesh::twin(g));
    if (inside) {
      s.turn[k] = 0;  // padded: w is inside the region
    } else {
      if (vertexMark_[w.idx] == stamp_) {
        s.blockers.push_back(w.idx);
        s.problem = RegionProblem::Pinch;
      }
      if (singular_[w.idx]) {
        s.blockers.push_back(w.idx);
        if (s.problem == RegionProblem::None) s.problem = RegionProblem::IrregularFence;
      }
      vertexMark_[w.idx] = stamp_;
    }
    o += s.turn[k];
  }
  s.valence = o;
  if (!s.valid()) return s;
  // Singular vertices inside: every vertex of a region face that is not a fence vertex.
  for (uint32_t i = 0; i < count; ++i)
    m_.forEachHalfedge(FaceId(faces[i]), [&](HalfedgeId h) {
      const uint32_t w = m_.tail(h).idx;
      if (vertexMark_[w] == stamp_) return;
      vertexMark_[w] = stamp_;
      s.singularInside += singular_[w];
    });
  return s;
}

namespace {

// Identification (§3.6) into `out`, whose per-element tables are set up: regions are appended.
// seedList null: every singular vertex seeds, and every singular vertex left inside no region gets
// its degenerate region. seedList given (re-identification, sorted): only they seed; faces of live
// regions and the one-rings of the other degenerate vertices are off limits; a seed that ends
// up inside a new region has its old degenerate region marked Dissolved.
void identifyInto(const LayoutMesh& lm, const FencedRegionOptions& options, double tmax,
                  const std::vector<uint32_t>* seedList, uint8_t generation, bool regularOnly,
                  FencedRegions& out) {
  const HalfedgeMesh& m = lm.mesh();
  const uint32_t nV = m.vertexCount(), nF = m.faceCount();
  const std::vector<uint8_t>& singular = out.vertexSingular;
  const std::vector<double>& area = out.faceAreas;
  const uint32_t firstNew = static_cast<uint32_t>(out.regions.size());
  std::vector<uint32_t> faceWork(nF, kInvalidIndex);
  std::vector<uint8_t> forbidden(nF, 0);  // around a degenerate region
  std::vector<uint8_t> degenerate(nV, 0);
  std::vector<Work> work;
  RegionAnalyzer analyzer(m, singular);

  auto oneRing = [&](uint32_t v, std::vector<uint32_t>& faces) {
    m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) {
      if (!m.isBoundary(h)) faces.push_back(m.face(h).idx);
    });
  };
  auto makeDegenerate = [&](uint32_t v) {
    if (degenerate[v]) return;
    degenerate[v] = 1;
    std::vector<uint32_t> ring;
    oneRing(v, ring);
    for (uint32_t f : ring) forbidden[f] = 1;
  };

  std::vector<uint32_t> seedOrder;
  if (seedList) {
    seedOrder = *seedList;
    std::vector<uint8_t> isSeed(nV, 0);
    for (uint32_t s : seedOrder) isSeed[s] = 1;
    for (uint32_t f = 0; f < nF; ++f) forbidden[f] = out.faceRegion[f] != kInvalidIndex;
    for (uint32_t v = 0; v < nV; ++v) {
      const uint32_t r = out.vertexRegion[v];
      if (singular[v] && !isSeed[v] && r != kInvalidIndex && out.regions[r].kind == RegionKind::Degenerate)
        makeDegenerate(v);
    }
  } else {
    seedOrder.resize(nV);
    for (uint32_t v = 0; v < nV; ++v) seedOrder[v] = v;
  }

  // 1. Initialization.
  std::vector<uint32_t> cur, members, added, stack;
  std::vector<uint8_t> inCur(nF, 0);
  for (uint32_t s : seedOrder) {
    if (!singular[s] || degenerate[s]) continue;
    bool covered = true;  // already inside a region: every face of s in one region
    uint32_t coveringWork = kInvalidIndex;
    m.forEachOutgoing(VertexId(s), [&](HalfedgeId h) {
      if (m.isBoundary(h)) return;
      const uint32_t w = faceWork[m.face(h).idx];
      if (w == kInvalidIndex || (coveringWork != kInvalidIndex && w != coveringWork)) covered = false;
      coveringWork = w;
    });
    if (covered && coveringWork != kInvalidIndex) {
      const RegionShape& sh = analyzer.analyze(work[coveringWork].faces);
      bool onFence = false;
      for (uint32_t k = 0; k < sh.loop.size(); ++k) onFence |= m.head(HalfedgeId(sh.loop[k])).idx == s;
      if (!onFence) continue;
    }
    cur.clear(), members.clear();
    bool giveUp = false;
    double curArea = 0;
    auto addFaces = [&](const std::vector<uint32_t>& faces) {
      for (uint32_t f : faces) {
        if (inCur[f]) continue;
        if (forbidden[f]) {
          giveUp = true;
          continue;
        }
        const uint32_t w = faceWork[f];
        if (w != kInvalidIndex && work[w].alive) {  // absorb the region met
          work[w].alive = false;
          for (uint32_t g : work[w].faces)
            if (!inCur[g]) inCur[g] = 1, cur.push_back(g), curArea += area[g];
          members.insert(members.end(), work[w].members.begin(), work[w].members.end());
          continue;
        }
        inCur[f] = 1, cur.push_back(f), curArea += area[f];
      }
    };
    auto addMember = [&](uint32_t v) {
      if (std::find(members.begin(), members.end(), v) != members.end()) return false;
      if (degenerate[v]) {
        giveUp = true;
        return false;
      }
      members.push_back(v);
      added.clear();
      oneRing(v, added);
      addFaces(added);
      return true;
    };
    addMember(s);
    for (uint32_t step = 0; !giveUp; ++step) {
      if (curArea > tmax || step >= options.maxInitSteps) {
        giveUp = true;
        break;
      }
      const RegionShape& sh = analyzer.analyze(cur);
      if (sh.valid()) {
        if (sh.valence < 2) giveUp = true;
        break;
      }
      bool grew = false;
      if (sh.problem == RegionProblem::IrregularFence || sh.problem == RegionProblem::Pinch) {
        const std::vector<uint32_t> blockers = sh.blockers;
        for (uint32_t b : blockers) {
          if (singular[b]) {
            grew |= addMember(b);
          } else {  // a pinch at a regular vertex: take its one-ring
            added.clear();
            oneRing(b, added);
            const size_t before = cur.size();
            addFaces(added);
            grew |= cur.size() != before;
          }
        }
      } else if (sh.problem == RegionProblem::Annulus) {
        // Fill the small side of a fence loop: a bounded flood fill across it, off the region.
        const std::vector<uint32_t> seeds = sh.innerLoopSeeds;
        for (uint32_t seed : seeds) {
          const FaceId f0 = m.face(HalfedgeMesh::twin(HalfedgeId(seed)));
          if (!f0.valid()) continue;
          std::vector<uint32_t> fill(1, f0.idx);
          inCur[f0.idx] = 2;
          double fillArea = 0;
          bool closed = true;
          for (size_t i = 0; i < fill.size() && closed; ++i) {
            const uint32_t f = fill[i];
            fillArea += area[f];
            if (curArea + fillArea > tmax || forbidden[f]) closed = false;
            m.forEachHalfedge(FaceId(f), [&](HalfedgeId e) {
              const FaceId n = m.face(HalfedgeMesh::twin(e));
              if (n.valid() && !inCur[n.idx]) inCur[n.idx] = 2, fill.push_back(n.idx);
            });
          }
          for (uint32_t f : fill) inCur[f] = 0;
          if (!closed) continue;
          const size_t before = cur.size();
          addFaces(fill);
          grew |= cur.size() != before;
          break;  // re-analyze
        }
      }
      if (!grew) giveUp = true;
    }
    for (uint32_t f : cur) inCur[f] = 0;
    if (giveUp) {
      ++out.report.initGivenUp;
      for (uint32_t f : cur)
        if (faceWork[f] != kInvalidIndex && !work[faceWork[f]].alive) faceWork[f] = kInvalidIndex;
      for (uint32_t v : members) makeDegenerate(v);
      if (std::find(members.begin(), members.end(), s) == members.end()) makeDegenerate(s);
      continue;
    }
    Work w;
    w.faces = cur;
    w.validFaces = cur;
    w.members = members;
    w.start = m.position(VertexId(s));
    w.area = curArea;
    w.valence = analyzer.analyze(cur).valence;
    const uint32_t id = static_cast<uint32_t>(work.size());
    for (uint32_t f : cur) faceWork[f] = id;
    work.push_back(std::move(w));
  }
  // A region absorbed into one given up later: its faces are free now.
  for (uint32_t f = 0; f < nF; ++f)
    if (faceWork[f] != kInvalidIndex && !work[faceWork[f]].alive) faceWork[f] = kInvalidIndex;

  // 2. Merging by expansion, closest face to a region's start first.
  std::vector<uint32_t> parent(work.size());
  for (uint32_t i = 0; i < work.size(); ++i) parent[i] = i;
  auto root = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  if (options.merge) {
    struct Op {
      double d2;
      uint32_t face, region;
      bool operator<(const Op& o) const {  // max-heap on (-d2, face, region): deterministic
        if (d2 != o.d2) return d2 > o.d2;
        if (face != o.face) return face > o.face;
        return region > o.region;
      }
    };
    std::priority_queue<Op> heap;
    auto pushNeighbours = [&](uint32_t r, uint32_t f) {
      m.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
        const FaceId n = m.face(HalfedgeMesh::twin(h));
        if (n.valid() && faceWork[n.idx] != r)
          heap.push({distance2(faceCentroid(m, n), work[r].start), n.idx, r});
      });
    };
    for (uint32_t r = 0; r < work.size(); ++r) {
      Work& w = work[r];
      if (!w.alive || w.valence == 4) continue;
      w.grows = true;
      for (uint32_t f : w.faces) pushNeighbours(r, f);
    }
    std::vector<uint32_t> uni;
    while (!heap.empty()) {
      const Op op = heap.top();
      heap.pop();
      const uint32_t r = root(op.region);
      Work& w = work[r];
      if (!w.alive || !w.grows) continue;
      const uint32_t owner = faceWork[op.face];
      if (owner == r || forbidden[op.face]) continue;
      if (owner == kInvalidIndex) {
        if (w.area + area[op.face] > tmax) continue;
        faceWork[op.face] = r;
        w.faces.push_back(op.face);
        w.area += area[op.face];
        ++out.report.expansions;
        pushNeighbours(r, op.face);
        continue;
      }
      Work& q = work[owner];
      if (!q.alive || q.valence == 4) continue;
      const int dw = 4 - w.valence, dq = 4 - q.valence;
      if (!((dw > 0 && dq < 0) || (dw < 0 && dq > 0))) continue;
      // §3.6 caps the summed area; both regions have grown towards each other by then, and the
      // expansions that did not make the contact are undone by shrinking anyway. With
      // mergeShrunkCap the cap applies to the union shrunk back first (the region that stays).
      const bool over = w.area + q.area > tmax;
      if (over && !options.mergeShrunkCap) continue;
      uni = w.faces;
      uni.insert(uni.end(), q.faces.begin(), q.faces.end());
      const RegionShape& sh = analyzer.analyze(uni);
      if (!sh.valid() || sh.valence < 2) continue;
      const int32_t uniValence = sh.valence;
      double uniArea = w.area + q.area;
      if (over) {
        shrinkFaces(m, analyzer, w.start, uni);
        uniArea = 0;
        for (uint32_t f : uni) uniArea += area[f];
        if (uniArea > tmax) continue;
        ++out.report.shrunkMerges;
      }
      ++out.report.merges;
      for (uint32_t f : w.faces) faceWork[f] = kInvalidIndex;
      for (uint32_t f : q.faces) faceWork[f] = kInvalidIndex;
      for (uint32_t f : uni) faceWork[f] = r;
      w.faces = uni;
      w.validFaces = uni;
      w.area = uniArea;
      w.valence = uniValence;
      if (over)  // shrunk: it may grow again from its new fence
        for (uint32_t f : uni) pushNeighbours(r, f);
      w.members.insert(w.members.end(), q.members.begin(), q.members.end());
      q.alive = false;
      q.faces.clear();
      parent[owner] = r;
      if (w.valence == 4) w.grows = false;
    }
  }

  // 3. Shrinking back.
  if (options.shrink) {
    for (uint32_t r = 0; r < work.size(); ++r) {
      Work& w = work[r];
      if (!w.alive) continue;
      // Undo the expansions that did not end in a merge: back to the last valid state.
      for (uint32_t f : w.faces) faceWork[f] = kInvalidIndex;
      w.faces = w.validFaces;
      out.report.shrunkFaces += shrinkFaces(m, analyzer, w.start, w.faces);
      w.area = 0;
      for (uint32_t f : w.faces) faceWork[f] = r, w.area += area[f];
    }
  }

  // Convexifying: a concave fence vertex takes the one outside face it has when the region stays
  // valid with the same valence and singularities (fewer motorcycles running along a fence into
  // a concave corner, where no stopping pair can be set).
  for (uint32_t r = 0; r < work.size(); ++r) {
    Work& w = work[r];
    if (!w.alive) continue;
    for (uint32_t pass = 0; pass < options.convexifyPasses; ++pass) {
      const RegionShape sh0 = analyzer.analyze(w.faces);
      if (!sh0.valid()) break;
      bool changed = false;
      for (size_t k = 0; k < sh0.loop.size(); ++k) {
        if (sh0.turn[k] != -1) continue;
        const HalfedgeId h(sh0.loop[k]);
        if (m.isBoundary(m.head(h))) continue;
        const FaceId f = m.face(HalfedgeMesh::twin(h));
        if (!f.valid() || faceWork[f.idx] != kInvalidIndex || forbidden[f.idx]) continue;
        if (w.area + area[f.idx] > tmax * options.convexifyTmax) continue;
        w.faces.push_back(f.idx);
        const RegionShape& sh = analyzer.analyze(w.faces);
        if (!sh.valid() || sh.valence != sh0.valence || sh.singularInside != sh0.singularInside) {
          w.faces.pop_back();
          continue;
        }
        faceWork[f.idx] = r;
        w.area += area[f.idx];
        ++out.report.convexified;
        changed = true;
        break;  // the loop changed: analyze again
      }
      if (!changed) break;
    }
  }

  // Final regions: valid ones kept, invalid ones (a merge left unrepairable) given up.
  for (uint32_t r = 0; r < work.size(); ++r) {
    Work& w = work[r];
    if (!w.alive) continue;
    const RegionShape& sh = analyzer.analyze(w.faces);
    if (!sh.valid() || sh.valence < 2) {
      ++out.report.initGivenUp;
      for (uint32_t v : w.members) makeDegenerate(v);
      for (uint32_t f : w.faces) faceWork[f] = kInvalidIndex;
      continue;
    }
    if (sh.valence != 4 && (sh.singularInside == 1 || regularOnly)) {
      if (regularOnly && sh.singularInside != 1) {  // kept degenerate: only regular ones wanted
        for (uint32_t f : w.faces) faceWork[f] = kInvalidIndex;
        continue;
      }
      ++out.report.loneIrregular;  // the degenerate region of its one singular vertex
      for (uint32_t f : w.faces) faceWork[f] = kInvalidIndex;
      continue;
    }
    FencedRegion R;
    R.kind = sh.valence == 4 ? RegionKind::Regular : RegionKind::Irregular;
    R.valence = sh.valence;
    R.generation = generation;
    R.area = w.area;
    R.singularities = sh.singularInside;
    R.firstFace = static_cast<uint32_t>(out.faces.size());
    R.faceCount = static_cast<uint32_t>(w.faces.size());
    std::vector<uint32_t> sorted = w.faces;
    std::sort(sorted.begin(), sorted.end());
    out.faces.insert(out.faces.end(), sorted.begin(), sorted.end());
    R.firstLoop = static_cast<uint32_t>(out.loopHalfedges.size());
    R.loopCount = static_cast<uint32_t>(sh.loop.size());
    const uint32_t id = static_cast<uint32_t>(out.regions.size());
    for (uint32_t k = 0; k < sh.loop.size(); ++k) {
      out.halfedgeLoop[sh.loop[k]] = R.firstLoop + k;
      out.loopHalfedges.push_back(sh.loop[k]);
      out.loopOrientation.push_back(sh.orientation[k]);
      out.loopTurn.push_back(sh.turn[k]);
    }
    for (uint32_t f : sorted) out.faceRegion[f] = id;
    out.regions.push_back(R);
  }
  // Inside vertices: every vertex whose faces all lie in one region and that is not on its fence.
  const uint32_t newRegions = static_cast<uint32_t>(out.regions.size()) - firstNew;
  if (seedList) out.report.reidentified += newRegions;
  const uint32_t firstNewLoop = newRegions ? out.regions[firstNew].firstLoop
                                           : static_cast<uint32_t>(out.loopHalfedges.size());
  std::vector<uint8_t> onFence(nV, 0);
  for (uint32_t i = firstNewLoop; i < out.loopHalfedges.size(); ++i) {
    const uint32_t h = out.loopHalfedges[i];
    const HalfedgeId g(h);
    const uint32_t p = out.halfedgeLoop[h];
    // Padded-inside vertices (between two mesh-boundary halfedges) are inside.
    const uint32_t r = out.faceRegion[m.face(g).idx];
    const FencedRegion& R = out.regions[r];
    const uint32_t nextP = p + 1 == R.firstLoop + R.loopCount ? R.firstLoop : p + 1;
    const bool inside = m.isBoundary(HalfedgeMesh::twin(g)) &&
                        m.isBoundary(HalfedgeMesh::twin(HalfedgeId(out.loopHalfedges[nextP])));
    if (!inside) onFence[m.head(g).idx] = 1;
  }
  // The vertices of the new regions' faces (all vertices at the first identification).
  std::vector<uint32_t> candidates;
  if (seedList) {
    for (uint32_t r = firstNew; r < out.regions.size(); ++r)
      for (uint32_t i = out.regions[r].firstFace; i < out.regions[r].firstFace + out.regions[r].faceCount; ++i)
        m.forEachHalfedge(FaceId(out.faces[i]), [&](HalfedgeId h) {
          const uint32_t v = m.tail(h).idx;
          if (!onFence[v]) onFence[v] = 2, candidates.push_back(v);
        });
  } else {
    candidates = std::move(seedOrder);
  }
  for (uint32_t v : candidates) {
    if (m.isIsolated(VertexId(v)) || onFence[v] == 1) continue;
    uint32_t r = kInvalidIndex;
    bool all = true;
    m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) {
      if (m.isBoundary(h)) return;
      const uint32_t fr = out.faceRegion[m.face(h).idx];
      if (fr == kInvalidIndex || (r != kInvalidIndex && fr != r)) all = false;
      r = fr;
    });
    if (!all || r == kInvalidIndex || r < firstNew) continue;
    const uint32_t old = out.vertexRegion[v];
    if (old != kInvalidIndex) {  // a seed: its degenerate region is replaced
      RA_CHECK(seedList && out.regions[old].kind == RegionKind::Degenerate);
      out.regions[old].kind = RegionKind::Dissolved;
    }
    out.vertexRegion[v] = r;
  }
  if (seedList) return;
  // Degenerate regions: every singular vertex inside no region.
  for (uint32_t v = 0; v < nV; ++v) {
    if (!singular[v] || out.vertexRegion[v] != kInvalidIndex) continue;
    FencedRegion R;
    R.kind = RegionKind::Degenerate;
    R.vertex = v;
    R.valence = static_cast<int32_t>(m.isBoundary(VertexId(v)) ? m.valence(VertexId(v)) + 1
                                                               : m.valence(VertexId(v)));
    R.singularities = 1;
    out.vertexRegion[v] = static_cast<uint32_t>(out.regions.size());
    out.regions.push_back(R);
  }
}

}  // namespace

FencedRegions identifyFencedRegions(const LayoutMesh& lm, const FencedRegionOptions& options) {
  const HalfedgeMesh& m = lm.mesh();
  const HalfedgeMesh& in = *lm.input;
  const uint32_t nV = m.vertexCount(), nF = m.faceCount();
  FencedRegions out;
  out.vertexSingular = singularVertices(m);
  for (uint8_t s : out.vertexSingular) out.report.singularities += s;
  double inputArea = 0;
  for (uint32_t f = 0; f < in.faceCount(); ++f) inputArea += faceArea(in, FaceId(f));
  out.tmaxArea = in.faceCount() ? options.tmax * inputArea / in.faceCount() : 0;
  out.faceAreas.resize(nF);
  for (uint32_t f = 0; f < nF; ++f) out.faceAreas[f] = faceArea(m, FaceId(f));
  out.faceRegion.assign(nF, kInvalidIndex);
  out.vertexRegion.assign(nV, kInvalidIndex);
  out.halfedgeLoop.assign(m.halfedgeCount(), kInvalidIndex);
  identifyInto(lm, options, out.tmaxArea, nullptr, 0, false, out);
  out.recount();
  return out;
}

uint32_t reidentifyRegions(FencedRegions& F, const LayoutMesh& lm, std::vector<uint32_t> seeds,
                           double tmaxScale, uint8_t generation, bool regularOnly,
                           const FencedRegionOptions& options) {
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  const uint32_t before = static_cast<uint32_t>(F.regions.size());
  identifyInto(lm, options, F.tmaxArea * tmaxScale, &seeds, generation, regularOnly, F);
  F.recount();
  return static_cast<uint32_t>(F.regions.size()) - before;
}

void dissolveRegion(FencedRegions& F, const HalfedgeMesh& m, uint32_t r) {
  FencedRegion& R = F.regions[r];
  RA_CHECK(R.kind == RegionKind::Regular || R.kind == RegionKind::Irregular);
  --(R.kind == RegionKind::Regular ? F.report.regular : F.report.irregular);
  R.kind = RegionKind::Dissolved;
  ++F.report.dissolved;
  std::vector<uint32_t> singular;
  for (uint32_t i = R.firstFace; i < R.firstFace + R.faceCount; ++i) {
    const uint32_t f = F.faces[i];
    F.faceRegion[f] = kInvalidIndex;
    m.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
      const uint32_t v = m.tail(h).idx;
      if (F.vertexRegion[v] == r) {
        F.vertexRegion[v] = kInvalidIndex;
        if (F.vertexSingular[v]) singular.push_back(v);
      }
    });
  }
  for (uint32_t k = R.firstLoop; k < R.firstLoop + R.loopCount; ++k)
    F.halfedgeLoop[F.loopHalfedges[k]] = kInvalidIndex;
  std::sort(singular.begin(), singular.end());
  singular.erase(std::unique(singular.begin(), singular.end()), singular.end());
  const uint8_t generation = R.generation;  // R dangles once regions grow below
  for (uint32_t v : singular) {
    FencedRegion D;
    D.kind = RegionKind::Degenerate;
    D.vertex = v;
    D.valence = static_cast<int32_t>(m.isBoundary(VertexId(v)) ? m.valence(VertexId(v)) + 1
                                                               : m.valence(VertexId(v)));
    D.singularities = 1;
    D.generation = generation;
    F.vertexRegion[v] = static_cast<uint32_t>(F.regions.size());
    F.regions.push_back(D);
  }
  F.report.degenerate += static_cast<uint32_t>(singular.size());  // recount() in O(1)
}

}  // namespace rectatlas::core::layout
