// Non-convex allowed sets (docs/allocation.md#combinations): an azimuth whose sector is wider than
// 90 deg, or a unit with forbidden zones, may point its thrust along a union of arcs. Each arc is
// covered by convex pieces (sectors of at most 180 deg); a combination takes one piece per such
// thruster and is an ordinary convex layout, whose table keeps every guarantee a convex table has.
#pragma once

#include <vector>

#include "thrustlut/layout.hpp"

namespace thrustlut {

/// Most combinations a layout may have: the product of its thrusters' piece counts.
inline constexpr int kMaxEnumeratedCombinations = 64;

/// An arc of allowed thrust directions, body frame: [start, start + width] in the positive sense
/// (rad; width in (0, 2 pi], 2 pi = every direction).
struct Arc {
  double start = 0.0;
  double width = 0.0;
};

/// A convex piece of a thruster's allowed set: thrust directions centre +- half_width (body frame,
/// rad). half_width is in (0, pi/2], or pi for the whole plane (a full turn without zones).
struct Piece {
  double centre = 0.0;
  double half_width = 0.0;
};

/// The directions thruster t may thrust along: its sector (azimuth) or the full turn (azimuth-360),
/// minus its forbidden zones, as disjoint arcs in increasing order of start. A tunnel's are its
/// mount and the opposite direction (two arcs of width 0), a fixed unit's its mount alone.
std::vector<Arc> AllowedArcs(const Thruster& t);

/// The convex pieces of t's allowed set (empty when !t.pieced()): an arc of at most 180 deg is one
/// piece (or two overlapping ones of 3/4 of it, when it is within 0.02 deg short of 180, where one
/// sector's edges cannot be told apart: see layout.cpp); a wider arc ceil(W / 180 deg) half-planes
/// spread evenly over it, overlapping; a full turn without zones one piece, the whole plane.
std::vector<Piece> Pieces(const Thruster& t);

/// True when the body-frame direction `angle` (rad) is within `tolerance` rad of t's allowed arcs.
bool DirectionAllowed(const Thruster& t, double angle, double tolerance);

/// Number of combinations: the product over thrusters of max(1, piece count).
long CombinationCount(const Layout& layout);

/// The convex layout of one combination: `piece[i]` is the index into Pieces(thruster i) for a
/// pieced thruster (0 otherwise). A pieced thruster becomes an azimuth with its piece's centre as
/// mount and its half-width as swing (an azimuth-360 for the whole plane), without zones.
Layout CombinationLayout(const Layout& layout, const std::vector<int>& piece);

/// Every combination's piece indices, thruster 0's piece the slowest-changing.
std::vector<std::vector<int>> EnumerateCombinations(const Layout& layout);

/// Wraps an angle to (-pi, pi].
double WrapAngle(double angle);

}  // namespace thrustlut
