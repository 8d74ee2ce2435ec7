#include "thrustlut/pieces.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace thrustlut {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
// A sector within this of 180 deg wide (but short of it) is served by two overlapping pieces:
// one piece's edges would be within 0.02 deg of one line (layout.cpp refuses such a swing).
constexpr double kGapWidth = 2.0 * 89.99 * kPi / 180.0;

// a reduced to [0, 2 pi).
double Turn(double a) {
  double r = std::fmod(a, kTwoPi);
  if (r < 0.0) r += kTwoPi;
  return r >= kTwoPi ? 0.0 : r;
}

}  // namespace

double ForbiddenZone::width() const {
  const double w = Turn(to - from);
  return w == 0.0 ? kTwoPi : w;
}

bool Thruster::pieced() const {
  if (fixed_axis()) return false;
  return !forbidden_zones.empty() || (type == ThrusterType::kAzimuth && max_swing > kPi / 2);
}

double WrapAngle(double angle) {
  double w = std::remainder(angle, kTwoPi);
  if (w <= -kPi) w += kTwoPi;
  return w;
}

std::vector<Arc> AllowedArcs(const Thruster& t) {
  if (t.type == ThrusterType::kFixed) return {{t.mount_angle, 0.0}};
  if (t.fixed_axis()) return {{t.mount_angle, 0.0}, {WrapAngle(t.mount_angle + kPi), 0.0}};
  const bool full = t.type == ThrusterType::kAzimuth360 || t.max_swing >= kPi;
  const double base = full ? t.mount_angle - kPi : t.mount_angle - t.max_swing;
  const double span = full ? kTwoPi : 2.0 * t.max_swing;
  // Zones relative to the base arc's start, as intervals of [0, 2 pi + width).
  std::vector<std::pair<double, double>> cut;
  for (const ForbiddenZone& z : t.forbidden_zones) {
    const double a = Turn(z.from - base);
    const double b = a + z.width();
    cut.emplace_back(a, std::min(b, kTwoPi));
    if (b > kTwoPi) cut.emplace_back(0.0, b - kTwoPi);
  }
  std::sort(cut.begin(), cut.end());
  std::vector<std::pair<double, double>> keep;  // [0, span] minus the cuts
  double at = 0.0;
  for (const auto& [a, b] : cut) {
    if (a > at) keep.emplace_back(at, std::min(a, span));
    at = std::max(at, b);
    if (at >= span) break;
  }
  if (at < span) keep.emplace_back(at, span);
  std::vector<Arc> arcs;
  for (const auto& [a, b] : keep) {
    if (b > a) arcs.push_back({base + a, b - a});
  }
  // A full turn's ends meet: the last arc continues into the first.
  if (full && arcs.size() >= 2 && keep.front().first == 0.0 && keep.back().second == span) {
    arcs.front().start = arcs.back().start;
    arcs.front().width += arcs.back().width;
    arcs.pop_back();
  }
  for (Arc& a : arcs) a.start = WrapAngle(a.start);
  std::sort(arcs.begin(), arcs.end(), [](const Arc& x, const Arc& y) { return x.start < y.start; });
  return arcs;
}

std::vector<Piece> Pieces(const Thruster& t) {
  std::vector<Piece> pieces;
  if (!t.pieced()) return pieces;
  for (const Arc& arc : AllowedArcs(t)) {
    const double w = arc.width;
    if (w >= kTwoPi) {
      pieces.push_back({t.mount_angle, kPi});
    } else if (w > kPi) {
      const int k = static_cast<int>(std::ceil(w / kPi - 1e-12));
      for (int j = 0; j < k; ++j) {
        pieces.push_back({WrapAngle(arc.start + kPi / 2 + j * (w - kPi) / (k - 1)), kPi / 2});
      }
    } else if (w > kGapWidth && w < kPi) {
      const double h = 0.375 * w;
      pieces.push_back({WrapAngle(arc.start + h), h});
      pieces.push_back({WrapAngle(arc.start + w - h), h});
    } else {
      pieces.push_back({WrapAngle(arc.start + w / 2), w == kPi ? kPi / 2 : w / 2});
    }
  }
  return pieces;
}

bool DirectionAllowed(const Thruster& t, double angle, double tolerance) {
  for (const Arc& arc : AllowedArcs(t)) {
    if (arc.width >= kTwoPi) return true;
    const double u = Turn(angle - arc.start + tolerance);
    if (u <= arc.width + 2.0 * tolerance) return true;
  }
  return false;
}

long CombinationCount(const Layout& layout) {
  long count = 1;
  for (const Thruster& t : layout.thrusters) {
    const long k = static_cast<long>(Pieces(t).size());
    count *= std::max(1L, k);
    if (count > 1L << 40) return count;
  }
  return count;
}

Layout CombinationLayout(const Layout& layout, const std::vector<int>& piece) {
  Layout out = layout;
  for (size_t i = 0; i < out.thrusters.size(); ++i) {
    Thruster& t = out.thrusters[i];
    if (!t.pieced()) continue;
    const Piece p = Pieces(layout.thrusters[i]).at(static_cast<size_t>(piece.at(i)));
    t.forbidden_zones.clear();
    t.mount_angle = WrapAngle(p.centre);
    if (p.half_width >= kPi) {
      t.type = ThrusterType::kAzimuth360;
      t.max_swing = kPi;
    } else {
      t.type = ThrusterType::kAzimuth;
      t.max_swing = p.half_width;
    }
  }
  return out;
}

std::vector<std::vector<int>> EnumerateCombinations(const Layout& layout) {
  const size_t n = layout.thrusters.size();
  std::vector<int> counts(n, 1);
  for (size_t i = 0; i < n; ++i) counts[i] = std::max<int>(1, static_cast<int>(Pieces(layout.thrusters[i]).size()));
  std::vector<std::vector<int>> all;
  std::vector<int> c(n, 0);
  while (true) {
    all.push_back(c);
    int i = static_cast<int>(n) - 1;
    while (i >= 0 && ++c[static_cast<size_t>(i)] == counts[static_cast<size_t>(i)]) c[static_cast<size_t>(i--)] = 0;
    if (i < 0) break;
  }
  return all;
}

}  // namespace thrustlut
