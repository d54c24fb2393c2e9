// The robust mode's exact arithmetic (tracer/core/exact/) against GMP rationals: expansion sums of
// random products spanning the whole float range, edge sides with their symbolic tie rule, and
// distance comparisons, on random floats and on lattice inputs full of exact zeros and ties.
#include <catch2/catch.hpp>

#include <gmpxx.h>

#include <cmath>
#include <random>

#include "tracer/core/exact/predicates.h"

using namespace kdt::tracer::exact;

namespace {

mpq_class q(float x) { return mpq_class(double(x)); }

struct QP {
  mpq_class x, y, z;
};
QP qp(P3 p) { return {q(p.x), q(p.y), q(p.z)}; }
QP sub(const QP& a, const QP& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
QP cross(const QP& a, const QP& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
mpq_class dot(const QP& a, const QP& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
int sgn(const mpq_class& v) { return mpq_sgn(v.get_mpq_t()); }

// spec/ROBUST.md's side, computed with rationals.
int reference_side(P3 a, P3 b, P3 o, P3 d) {
  const QP A = qp(a), B = qp(b), O = qp(o), D = qp(d);
  if (const int s = sgn(dot(cross(sub(A, O), sub(B, O)), D))) return s;
  const QP p = cross(sub(A, B), D);
  if (const int s = sgn(p.x)) return s;
  if (const int s = sgn(p.y)) return s;
  return sgn(p.z);
}

mpq_class reference_t(const Triangle& t, P3 o, P3 d) {
  const QP v0 = qp(t.v0), v1 = qp(t.v1), v2 = qp(t.v2), O = qp(o), D = qp(d);
  const QP n = cross(sub(v1, v0), sub(v2, v0));
  return dot(sub(v0, O), n) / dot(D, n);
}

// Floats of every magnitude kdt allows (2^-100 .. 2^120), both signs, some zeros; or small
// integers (a lattice: many exact zeros).
struct Floats {
  std::mt19937 rng;
  bool lattice;
  float operator()() {
    if (lattice) return float(int(rng() % 9) - 4);
    if (rng() % 16 == 0) return 0.0f;
    const float m = std::uniform_real_distribution<float>(1.0f, 2.0f)(rng);
    const int e = int(rng() % 221) - 100;
    return (rng() % 2 ? -1.0f : 1.0f) * std::ldexp(m, e);
  }
  P3 point() { return {(*this)(), (*this)(), (*this)()}; }
};

}  // namespace

TEST_CASE("expansions sum products of floats exactly", "[tracer][exact]") {
  Floats f{std::mt19937(1), false};
  for (int trial = 0; trial < 2000; ++trial) {
    Sum s;
    mpq_class ref = 0;
    const int terms = 1 + int(f.rng() % 40);
    for (int i = 0; i < terms; ++i) {
      const float x = f(), y = f(), z = f();
      const double sign = f.rng() % 2 ? 1.0 : -1.0;
      add_triple(s, x, y, z, sign);
      ref += mpq_class(sign) * q(x) * q(y) * q(z);
      if (i % 3 == 0) {  // and cancel some terms exactly
        add_triple(s, x, y, z, -sign);
        ref -= mpq_class(sign) * q(x) * q(y) * q(z);
      }
    }
    REQUIRE_FALSE(s.overflow);
    REQUIRE(s.sign() == sgn(ref));
    Sum c = s;
    c.compress();
    REQUIRE(c.sign() == sgn(ref));
    REQUIRE(c.n <= s.n);
  }
}

TEST_CASE("edge sides and their tie rule equal the rational reference", "[tracer][exact]") {
  for (const bool lattice : {false, true}) {
    Floats f{std::mt19937(lattice ? 3 : 2), lattice};
    int zeros = 0;
    for (int trial = 0; trial < 20000; ++trial) {
      const P3 a = f.point(), b = f.point(), o = f.point(), d = f.point();
      const int expected = reference_side(a, b, o, d);
      INFO("lattice " << lattice << ", trial " << trial);
      REQUIRE(side_sign(a, b, o, d) == expected);
      // The two triangles of an edge see opposite sides, ties included.
      REQUIRE(side_sign(b, a, o, d) == -expected);
      Sum s;
      add_side(s, a, b, o, d);
      zeros += s.sign() == 0;
    }
    if (lattice) CHECK(zeros > 200);  // the tie rule was exercised
  }
}

TEST_CASE("distance comparisons equal the rational reference", "[tracer][exact]") {
  for (const bool lattice : {false, true}) {
    Floats f{std::mt19937(lattice ? 5 : 4), lattice};
    int ties = 0;
    for (int trial = 0; trial < 5000; ++trial) {
      const Triangle a{f.point(), f.point(), f.point()}, b{f.point(), f.point(), f.point()};
      const P3 o = f.point(), d = f.point();
      const QP D = qp(d);
      auto den = [&](const Triangle& t) { return dot(D, cross(sub(qp(t.v1), qp(t.v0)), sub(qp(t.v2), qp(t.v0)))); };
      if (sgn(den(a)) == 0 || sgn(den(b)) == 0) continue;
      const mpq_class ta = reference_t(a, o, d), tb = reference_t(b, o, d);
      INFO("lattice " << lattice << ", trial " << trial);
      REQUIRE(compare_distances(a, b, o, d) == sgn(ta - tb));
      const float bound = lattice ? float(int(f.rng() % 5) - 2) : f();
      REQUIRE(compare_distance(a, o, d, bound) == sgn(ta - q(bound)));
      REQUIRE(compare_distance(a, o, d, 0.0f) == sgn(ta));
      ties += sgn(ta - tb) == 0 || sgn(ta - q(bound)) == 0;
    }
    if (lattice) CHECK(ties > 50);
  }
}

TEST_CASE("the double stage gives no sign the rationals contradict, near zero included", "[tracer][exact]") {
  // Origins on the edge's line, on a lattice point of it, or a few ulps off it: sides within
  // rounding of zero, where a loose bound would decide wrongly and a tight one must give up.
  std::mt19937 rng(7);
  Floats f{std::mt19937(8), false};
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  int decided = 0, undecided = 0, checked = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const float scale = std::ldexp(1.0f, int(rng() % 61) - 30), shift = std::ldexp(1.0f, int(rng() % 41) - 10);
    const P3 a{shift + scale * unit(rng), scale * unit(rng), scale * unit(rng)};
    const P3 b{shift + scale * unit(rng), scale * unit(rng), scale * unit(rng)};
    const float w = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
    P3 o{a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), a.z + w * (b.z - a.z)};
    for (int k = int(rng() % 4); k > 0; --k) o.y = std::nextafter(o.y, rng() % 2 ? 1e30f : -1e30f);
    const P3 d = trial % 2 ? f.point() : P3{unit(rng), unit(rng), unit(rng)};
    const int expected = reference_side(a, b, o, d);
    DoubleFilter filter;
    add_side(filter, a, b, o, d);
    const int fast = filter.sign();
    INFO("trial " << trial);
    if (fast != 0) REQUIRE(fast == expected);
    (fast != 0 ? decided : undecided) += 1;
    REQUIRE(side_sign(a, b, o, d) == expected);
    REQUIRE(side_sign_exact(a, b, o, d) == expected);
    // A crossing distance against an interval end at or a few ulps from it.
    const Triangle t{a, b, P3{a.x, a.y + scale, a.z - scale}};
    const QP D = qp(d);
    if (sgn(dot(D, cross(sub(qp(t.v1), qp(t.v0)), sub(qp(t.v2), qp(t.v0))))) == 0) continue;
    const mpq_class ref_t = reference_t(t, o, d);
    float bound = float(ref_t.get_d());
    for (int k = int(rng() % 3); k > 0; --k) bound = std::nextafter(bound, rng() % 2 ? 1e30f : -1e30f);
    if (!std::isfinite(bound)) continue;
    REQUIRE(compare_distance(t, o, d, bound) == sgn(ref_t - q(bound)));
    ++checked;
  }
  INFO(decided << " decided in double, " << undecided << " left to the expansions");
  CHECK(decided > 1000);    // the stage does its job
  CHECK(undecided > 100);   // and these cases reach its bound
  CHECK(checked > 10000);
}
