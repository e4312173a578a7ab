#pragma once
/// \file vec2.hpp
/// A plain 2-D vector of doubles for the hot loops (no alignment or expression templates, so
/// every operation is one visible IEEE operation and results do not depend on inlining).
#include <cmath>

namespace swarmform {

/// 2-D vector [m], [m/s] or dimensionless, by context.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator-(Vec2 a) { return {-a.x, -a.y}; }
constexpr Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
constexpr Vec2 operator*(Vec2 a, double s) { return {a.x * s, a.y * s}; }
constexpr Vec2 operator/(Vec2 a, double s) { return {a.x / s, a.y / s}; }
constexpr bool operator==(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }
/// Dot product.
constexpr double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// 2-D cross product (z of the 3-D cross product): positive when b is counter-clockwise of a.
constexpr double det(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
/// Squared length.
constexpr double abs_sq(Vec2 a) { return dot(a, a); }
/// Euclidean length.
inline double abs(Vec2 a) { return std::sqrt(abs_sq(a)); }
/// Unit vector of a (a must be non-zero).
inline Vec2 normalize(Vec2 a) { return a / abs(a); }

}  // namespace swarmform
