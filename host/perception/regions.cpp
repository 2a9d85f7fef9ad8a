#include <lieact/host/perception/regions.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lieact::perception {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

}  // namespace

double motion_disagreement(cv::Point2d a, cv::Point2d b, const RegionParams& p) noexcept {
  const double na = std::hypot(a.x, a.y), nb = std::hypot(b.x, b.y);
  if (na == 0.0 && nb == 0.0) return 0.0;
  if (na == 0.0 || nb == 0.0) return 2.0;
  const double dir = 1.0 - (a.x * b.x + a.y * b.y) / (na * nb);
  const double diff = std::hypot(a.x - b.x, a.y - b.y) / std::max(na, nb);
  return p.w_dir * dir + p.w_diff * diff;
}

double motion_disagreement_thesis(cv::Point2d a, cv::Point2d b, const RegionParams& p) noexcept {
  return p.w_dir * std::abs(a.x * b.y - a.y * b.x) + p.w_diff * std::hypot(a.x - b.x, a.y - b.y);
}

std::vector<MotionRegion> cluster_regions(const std::vector<FlowPoint>& pts, cv::Size frame,
                                          TimeSpan t, const RegionParams& p) {
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(pts.size()); ++i)
    if (pts[static_cast<std::size_t>(i)].moving) idx.push_back(i);
  const std::size_t n = idx.size();
  UnionFind uf(n);
  const double r2 = p.radius * p.radius;
  for (std::size_t a = 0; a < n; ++a) {
    const FlowPoint& fa = pts[static_cast<std::size_t>(idx[a])];
    for (std::size_t b = a + 1; b < n; ++b) {
      const FlowPoint& fb = pts[static_cast<std::size_t>(idx[b])];
      const double dx = static_cast<double>(fa.from.x - fb.from.x), dy = static_cast<double>(fa.from.y - fb.from.y);
      if (dx * dx + dy * dy > r2) continue;
      if (motion_disagreement(fa.residual, fb.residual, p) <= p.tau)
        uf.unite(static_cast<int>(a), static_cast<int>(b));
    }
  }
  struct Acc {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    double sx = 0, sy = 0, mx = 0, my = 0;
    int n = 0;
  };
  std::vector<Acc> acc(n);
  for (std::size_t a = 0; a < n; ++a) {
    Acc& c = acc[static_cast<std::size_t>(uf.find(static_cast<int>(a)))];
    const FlowPoint& f = pts[static_cast<std::size_t>(idx[a])];
    c.x0 = std::min(c.x0, f.from.x);
    c.y0 = std::min(c.y0, f.from.y);
    c.x1 = std::max(c.x1, f.from.x);
    c.y1 = std::max(c.y1, f.from.y);
    c.sx += static_cast<double>(f.from.x);
    c.sy += static_cast<double>(f.from.y);
    c.mx += static_cast<double>(f.residual.x);
    c.my += static_cast<double>(f.residual.y);
    ++c.n;
  }
  std::vector<Acc> groups;
  for (const Acc& c : acc)
    if (c.n >= p.min_points) groups.push_back(c);
  // Merge overlapping groups that move alike (intermediate regions -> one region).
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < groups.size() && !merged; ++a)
      for (std::size_t b = a + 1; b < groups.size() && !merged; ++b) {
        Acc& ga = groups[a];
        const Acc& gb = groups[b];
        const bool overlap = ga.x0 - static_cast<float>(p.margin) <= gb.x1 && gb.x0 - static_cast<float>(p.margin) <= ga.x1 &&
                             ga.y0 - static_cast<float>(p.margin) <= gb.y1 && gb.y0 - static_cast<float>(p.margin) <= ga.y1;
        if (!overlap) continue;
        if (motion_disagreement({ga.mx / ga.n, ga.my / ga.n}, {gb.mx / gb.n, gb.my / gb.n}, p) > p.tau) continue;
        ga.x0 = std::min(ga.x0, gb.x0);
        ga.y0 = std::min(ga.y0, gb.y0);
        ga.x1 = std::max(ga.x1, gb.x1);
        ga.y1 = std::max(ga.y1, gb.y1);
        ga.sx += gb.sx;
        ga.sy += gb.sy;
        ga.mx += gb.mx;
        ga.my += gb.my;
        ga.n += gb.n;
        groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(b));
        merged = true;
      }
  }
  std::vector<MotionRegion> out;
  const cv::Rect bounds(0, 0, frame.width, frame.height);
  for (const Acc& g : groups) {
    MotionRegion m;
    const int x0 = static_cast<int>(std::floor(g.x0)) - p.margin, y0 = static_cast<int>(std::floor(g.y0)) - p.margin;
    const int x1 = static_cast<int>(std::ceil(g.x1)) + p.margin, y1 = static_cast<int>(std::ceil(g.y1)) + p.margin;
    m.box = cv::Rect(x0, y0, x1 - x0, y1 - y0) & bounds;
    m.points = g.n;
    m.centroid = {g.sx / g.n, g.sy / g.n};
    // The mean of t(2) elements is exact: the group is abelian, BCH reduces to the sum.
    m.motion = {g.mx / g.n, g.my / g.n};
    m.feature = translation_feature(m.centroid.x, m.centroid.y, m.motion.x, m.motion.y, t);
    out.push_back(m);
  }
  return out;
}

}  // namespace lieact::perception
