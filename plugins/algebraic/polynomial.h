// Real roots of a univariate polynomial on an interval: isolate, then refine.
//
// The method (after Yuksel, "High-Performance Polynomial Root Finding for Graphics",
// HPG 2022): between two consecutive real roots of p' the polynomial p is monotone, so
// such an interval holds at most one root of p, and it holds one exactly when p changes
// sign across it. The roots of p' are found the same way from the roots of p'', and so
// on down to the quadratic (n-2)-th derivative, whose roots are explicit. Isolation
// therefore needs only evaluations of p and its derivatives, never a threshold on a count.
// Each sign-change interval is then refined by a safeguarded Newton iteration: a Newton
// step that leaves the current bracket (or divides by a zero derivative) is replaced by
// false position, a step that does not halve by bisection, so the iteration always
// converges, quadratically once Newton takes over. A closest-hit query stops at the first
// root and refines only the critical points before it.
//
// Tangent rays make double roots: p touches zero at a critical point without changing
// sign. Each evaluation carries a rigorous-style bound on its rounding error,
// err(x) = K eps sum_i mag_i |x|^i, where mag_i bounds the magnitudes whose (rounded)
// sum produced coefficient i. At a critical point c with |p(c)| <= err(c) the sign of
// p(c) is unknowable; c is then reported as a root, a "touch" when p has the same sign
// on both sides (a tangent) and a "crossing" otherwise. Everywhere else the computed
// signs are right, so every root is found exactly once, and a pair of roots closer than
// the rounding allows to resolve is reported as one touch.
//
// Why not Sturm sequences: the remainder sequence is computed by repeated polynomial
// division, whose rounding errors grow with the degree and are worst exactly where it
// matters (near-multiple roots make a remainder nearly vanish, and its computed sign
// decides the count); a wrong count is not detectable. The derivative chain above uses
// the exact derivative coefficients (i * c_i, no division) and decides only signs of
// values whose error bound is known. Its cost is O(n^2) evaluations plus the Newton
// steps (about 4 per refined root for the torus, measured).
//
// Everything is templated on the number type: the same code in float is the control
// that shows what double precision buys (tests/cpp/test_algebraic.cpp).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

namespace lancer::poly {

constexpr int kMaxDegree = 8;

template <typename T>
struct Root {
  T t = 0;
  bool crossing = true;  // p changes sign (odd multiplicity); false: a tangent touch
};

template <typename T>
inline T evaluate(const T* c, int n, T x) {
  T p = c[n];
  for (int i = n - 1; i >= 0; --i) p = p * x + c[i];
  return p;
}

// p(x) and p'(x) by one Horner pass.
template <typename T>
inline void evaluate(const T* c, int n, T x, T& p, T& dp) {
  p = c[n];
  dp = 0;
  for (int i = n - 1; i >= 0; --i) {
    dp = dp * x + p;
    p = p * x + c[i];
  }
}

// The rounding error bound of evaluate(c, n, x) when coefficient i carries a relative
// error on the scale of mag_i (|c_i| <= mag_i): K eps sum mag_i |x|^i, with K counting
// the operations of the coefficients' expansion and of Horner's rule (4n + 8), doubled.
template <typename T>
inline T errorBound(const T* mag, int n, T x) {
  T ax = std::abs(x), s = mag[n];
  for (int i = n - 1; i >= 0; --i) s = s * ax + mag[i];
  return T(8 * n + 16) * std::numeric_limits<T>::epsilon() * s;
}

// The root in (a, b) of p, monotone there, with fa = p(a) and fb = p(b) of opposite signs.
// Newton from the secant's point; a step that leaves the bracket (or divides by a zero
// derivative) is replaced by false position, and a step no shorter than half the one
// before by bisection, so the bracket always shrinks. It stops when the step is an ulp,
// or when |p(x)| is within the rounding noise of its evaluation at x (errorBound / 64:
// about the size of Horner's actual rounding, where further steps only chase noise).
template <typename T>
inline T refine(const T* c, const T* mag, int n, T a, T b, T fa, T fb) {
  const T eps = std::numeric_limits<T>::epsilon();
  const T noiseMax = errorBound(mag, n, std::max(std::abs(a), std::abs(b))) * T(1.0 / 64);
  T x = a - fa * (b - a) / (fb - fa);
  if (!(x > a && x < b)) x = T(0.5) * (a + b);
  T previous = 2 * (b - a);  // the previous step's length
  for (int it = 0; it < 128; ++it) {
    T p, dp;
    evaluate(c, n, x, p, dp);
    if (std::abs(p) <= noiseMax && std::abs(p) <= errorBound(mag, n, x) * T(1.0 / 64)) return x;
    if ((p < 0) == (fa < 0)) a = x, fa = p;
    else b = x, fb = p;
    T next = x - p / dp;
    if (!(next > a && next < b)) {
      next = a - fa * (b - a) / (fb - fa);
      if (!(next > a && next < b)) next = T(0.5) * (a + b);
    }
    T step = std::abs(next - x);
    if (step > T(0.5) * previous) next = T(0.5) * (a + b), step = T(0.5) * (b - a);
    previous = step;
    T tol = eps * std::max(std::abs(a), std::abs(b));
    if (step <= tol || b - a <= 2 * tol) return next;
    x = next;
  }
  return x;
}

// One level of the derivative chain, fed its points in increasing order: the interval's
// start, the critical points (the roots of the level below), then the interval's end.
// Between two points the level's polynomial is monotone: a sign change is one root,
// refined at once. A critical point whose value is within the rounding bound has an
// unknowable sign: it is a root itself (for the top level a "touch" when the known signs
// on both sides agree, a "crossing" otherwise), and the intervals beside it are not
// searched. Roots are handed to emit(t, crossing) in increasing order; emit returns true
// to stop the scan.
template <typename T>
struct LevelScan {
  const T* p;
  const T* mag;
  int k;
  T x0 = 0, v0 = 0, known = 0;  // the last point, its value, and the last known-sign value
  bool zero0 = false;
  T pending[kMaxDegree + 2];  // zero points waiting for the next known sign
  int npending = 0;

  LevelScan(const T* poly, const T* m, int degree, T start) : p(poly), mag(m), k(degree) {
    x0 = start;
    v0 = known = evaluate(p, k, start);
  }

  template <typename Emit>
  bool point(T x, bool end, Emit& emit) {
    T v = evaluate(p, k, x);
    if (!end && std::abs(v) <= errorBound(mag, k, x)) {
      pending[npending++] = x;
      x0 = x, v0 = v, zero0 = true;
      return false;
    }
    if (npending > 0) {
      bool crossing = (known > 0) != (v > 0) || known == 0 || v == 0;
      for (int i = 0; i < npending; ++i)
        if (emit(pending[i], crossing)) return true;
      npending = 0;
    } else if (!zero0 && ((v0 < 0 && v > 0) || (v0 > 0 && v < 0))) {
      if (emit(refine(p, mag, k, x0, x, v0, v), true)) return true;
    }
    x0 = x, v0 = known = v, zero0 = false;
    return false;
  }
};

// The real roots of a t^2 + b t + c in (lo, hi), sorted, as split points for the level
// above: a discriminant within rounding of zero gives its double root (harmless extra
// split), the stable form avoids cancellation (core/math/quadratic.h explains it).
template <typename T>
inline int quadraticSplits(T c, T b, T a, T lo, T hi, Root<T>* out) {
  int n = 0;
  T r[2];
  if (a == 0) {
    if (b == 0) return 0;
    r[n++] = -c / b;
  } else {
    T disc = b * b - 4 * a * c, tol = 8 * std::numeric_limits<T>::epsilon() * (b * b + std::abs(4 * a * c));
    if (disc < -tol) return 0;
    if (disc <= tol) {
      r[n++] = -b / (2 * a);
    } else {
      T q = T(-0.5) * (b + std::copysign(std::sqrt(disc), b));
      r[0] = q / a;
      r[1] = c / q;
      if (r[0] > r[1]) std::swap(r[0], r[1]);
      n = 2;
    }
  }
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (r[i] > lo && r[i] < hi) out[count++] = {r[i], true};
  return count;
}

// All real roots of the degree-n polynomial c (c[i] multiplies x^i) in (a, b), sorted,
// written to out (capacity n); returns their count, or only the first `limit` of them
// (a closest-hit query asks for one). mag[i] >= |c[i]| bounds the magnitudes behind each
// coefficient (for exact coefficients pass |c[i]|).
//
// Levels 1 and 2 (the (n-1)-th and (n-2)-th derivatives) have explicit roots; levels 3 to
// n-2 are scanned in full; level n-1, the critical points of p, is scanned lazily inside
// the scan of p itself, so that a query for the first root refines only the critical
// points before it.
template <typename T>
inline int findRoots(const T* c, const T* mag, int n, T a, T b, Root<T>* out, int limit = kMaxDegree) {
  while (n > 0 && c[n] == 0) --n;
  if (n <= 0 || !(a < b) || limit <= 0) return 0;
  if (n == 1) {
    T r = -c[0] / c[1];
    if (!(r > a && r < b)) return 0;
    out[0] = {r, true};
    return 1;
  }
  // d[k]: the (n-k)-th derivative, of degree k; m[k] its magnitude bounds.
  T d[kMaxDegree + 1][kMaxDegree + 1], m[kMaxDegree + 1][kMaxDegree + 1];
  for (int i = 0; i <= n; ++i) {
    d[n][i] = c[i];
    m[n][i] = std::max(mag[i], std::abs(c[i]));
  }
  for (int k = n - 1; k >= 1; --k)
    for (int i = 0; i <= k; ++i) {
      d[k][i] = d[k + 1][i + 1] * T(i + 1);
      m[k][i] = m[k + 1][i + 1] * T(i + 1);
    }
  // The roots of level `level`, in full.
  T pts[kMaxDegree + 1];
  int count = 0, level;
  if (n == 2) {
    T r = -d[1][0] / d[1][1];
    if (r > a && r < b) pts[count++] = r;
    level = 1;
  } else {
    Root<T> q[2];
    int nq = quadraticSplits(d[2][0], d[2][1], d[2][2], a, b, q);
    for (int i = 0; i < nq; ++i) pts[count++] = q[i].t;
    level = 2;
  }
  for (; level + 1 <= n - 2; ++level) {
    T next[kMaxDegree + 1];
    int found = 0;
    auto collect = [&](T t, bool) {
      next[found++] = t;
      return false;
    };
    LevelScan<T> scan(d[level + 1], m[level + 1], level + 1, a);
    for (int i = 0; i < count; ++i) scan.point(pts[i], false, collect);
    scan.point(b, true, collect);
    std::copy(next, next + found, pts);
    count = found;
  }
  // The top level, fed either the roots in hand (level == n - 1) or, lazily, the roots of
  // level n - 1 as its own scan finds them.
  int roots = 0;
  auto emitTop = [&](T t, bool crossing) {
    out[roots++] = {t, crossing};
    return roots >= limit;
  };
  LevelScan<T> top(d[n], m[n], n, a);
  if (level == n - 1) {
    for (int i = 0; i < count; ++i)
      if (top.point(pts[i], false, emitTop)) return roots;
  } else {
    auto feed = [&](T t, bool) { return top.point(t, false, emitTop); };
    LevelScan<T> critical(d[n - 1], m[n - 1], n - 1, a);
    for (int i = 0; i < count; ++i)
      if (critical.point(pts[i], false, feed)) return roots;
    if (critical.point(b, true, feed)) return roots;
  }
  top.point(b, true, emitTop);
  return roots;
}

// Coefficients of (o + s d)^k in s, for k = 0..maxPower: row k holds C(k, m) o^(k-m) d^m.
// The binomial expansion, term by term, exact up to the rounding of each product.
template <typename T>
inline void binomialPowers(T o, T d, int maxPower, T out[kMaxDegree + 1][kMaxDegree + 1]) {
  T op[kMaxDegree + 1], dp[kMaxDegree + 1];
  op[0] = dp[0] = 1;
  for (int k = 1; k <= maxPower; ++k) {
    op[k] = op[k - 1] * o;
    dp[k] = dp[k - 1] * d;
  }
  for (int k = 0; k <= maxPower; ++k) {
    T binom = 1;  // C(k, m), built incrementally and exact for k <= 8
    for (int m = 0; m <= k; ++m) {
      out[k][m] = binom * op[k - m] * dp[m];
      binom = binom * T(k - m) / T(m + 1);
    }
  }
}

}  // namespace lancer::poly
