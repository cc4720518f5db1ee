// Plants (plugins/lsystem): derivations against hand-derived words and counts, the seed's
// tDOL example, turtle geometry against known end points, and instancing against the same
// plant built flat.
//
//   - LSystem.AlgaeIsFibonacci: ABOP 1.2's a -> ab, b -> a: the words of steps 0-5 as
//     written in ABOP, and lengths that are Fibonacci numbers up to step 20.
//   - LSystem.BracketedCounts: F -> F[+F]F[-F]F, two steps: 25 F and 12 brackets of each kind.
//   - LSystem.Figure125Counts: ABOP Figure 1.25 (the seed's Figure 3.7-5), n = 7: step 1 is
//     p1's successor; the numbers of A, F, S and L follow the recurrences of the four
//     productions (a' = 3a, f' = 3a + f + s, s' = f, l' = 3a + s), 3^7 = 2187 A.
//   - LSystem.WorkIsBounded: a word that never grows is rewritten 16 times the module limit
//     in all, and no more.
//   - LSystem.Parametric / Conditions: A(x) : x < 3 -> F(x)A(x+1) stops at A(3); operator
//     precedence and the logical operators.
//   - LSystem.StochasticIsDeterministicForItsSeed: the same seed gives the same word,
//     another seed another; 10,000 draws of weights 1:3 within 3 sigma (control: the
//     weights swapped are 50 sigma away).
//   - LSystem.SyntaxErrors: exact messages and offsets.
//   - Timed.SeedExample: (a_r,0) with lifetimes 1 at t = 0.5, 1, 2, 2.75 and 3.5; at
//     t = 1 the letter is at its terminal age and has not divided (the "<=" reading; "<"
//     would give (a_l,0)(b_r,0)); the count at integer times is Fibonacci.
//   - Timed.LifetimesBelowTheTimesRoundingAreRefused: (a,1) -> (a,0) at t = 1e17, and
//     divisions past four times the letter limit; an axiom letter at its terminal age.
//   - Timed.ZeroLifetimeIsRefused.
//   - Turtle.EndPoints: F+F at 90 degrees, pitch, roll and turn around, against vectors
//     worked by hand; widths, tapering and the colour index; a square leaf.
//   - Turtle.UnbalancedBrackets: exact messages, and for numbers the turtle cannot draw with.
//   - Turtle.InstancedEqualsFlat: Figure 1.25's plant with instancing and without has the
//     same branches and leaves, point for point within 1e-5, and stores fewer.
//   - PlantShape.TaperedConeNormal: a cone of radii 0.5 and 0 over a unit length leans by
//     30 degrees; its hit and normal through Embree and the shape, and through a part's
//     transform (objectP in the plant's space).
//   - FractalTree.Counts / TipPosition / InstancedEqualsFlat.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>

#include "core/error.h"
#include "plugins/lsystem/fractal_tree.h"
#include "plugins/lsystem/grammar.h"
#include "plugins/lsystem/plant_shape.h"
#include "plugins/lsystem/timed.h"
#include "plugins/lsystem/turtle.h"

using namespace lancer;
using namespace lancer::lsystem;

namespace {

LSystem makeSystem(const std::string& axiom, const std::vector<std::string>& rules, uint64_t seed = 0,
                   std::vector<double> probabilities = {}) {
  std::vector<Production> productions;
  for (size_t i = 0; i < rules.size(); ++i) {
    productions.push_back(parseProduction(normaliseTypography(rules[i]), {}));
    if (i < probabilities.size()) productions.back().probability = probabilities[i];
  }
  return LSystem(parseWord(axiom, {}), std::move(productions), seed);
}

const std::vector<std::string> kFigure125 = {"A -> [&FL!A]/////’[&FL!A]///////’[&FL!A]", "F -> S/////F",
                                             "S -> FL", "L -> [’’’∧∧{-f+f+f-|-f+f+f}]"};

// Every branch (both ends, both radii) and leaf triangle of a plant, with parts applied.
std::vector<std::array<float, 9>> flatBranches(const PlantGeometry& g) {
  std::vector<std::array<float, 9>> out;
  for (const PlantPart& part : g.parts) {
    const PlantPiece& p = g.pieces[part.piece];
    double scale = 1;
    part.toPlant.isSimilarity(&scale);
    for (size_t k = 0; k < p.branchCount(); ++k) {
      Vec3f a = part.toPlant.point(p.branchPoints[2 * k].p),
            b = part.toPlant.point(p.branchPoints[2 * k + 1].p);
      out.push_back({a.x, a.y, a.z, b.x, b.y, b.z, float(p.branchPoints[2 * k].radius * scale),
                     float(p.branchPoints[2 * k + 1].radius * scale),
                     float(p.branchColor[k] + part.colorOffset)});
    }
  }
  return out;
}
std::vector<std::array<float, 9>> flatLeaves(const PlantGeometry& g) {
  std::vector<std::array<float, 9>> out;
  for (const PlantPart& part : g.parts) {
    const PlantPiece& p = g.pieces[part.piece];
    for (size_t k = 0; k < p.leafCount(); ++k) {
      std::array<float, 9> t;
      for (int v = 0; v < 3; ++v) {
        Vec3f q = part.toPlant.point(p.leafPositions[p.leafIndices[3 * k + v]]);
        t[3 * v] = q.x, t[3 * v + 1] = q.y, t[3 * v + 2] = q.z;
      }
      out.push_back(t);
    }
  }
  return out;
}
// Rows sorted on values that agree only to rounding may pair differently: each column is
// compared as a sorted list of its own.
template <size_t N>
float largestDifference(const std::vector<std::array<float, N>>& a,
                        const std::vector<std::array<float, N>>& b) {
  REQUIRE(a.size() == b.size());
  float worst = 0;
  for (size_t k = 0; k < N; ++k) {
    std::vector<float> x(a.size()), y(b.size());
    for (size_t i = 0; i < a.size(); ++i) x[i] = a[i][k], y[i] = b[i][k];
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - y[i]));
  }
  return worst;
}

bool near(const Vec3f& a, const Vec3d& b, double tolerance = 1e-5) {
  return length(Vec3d(a) - b) < tolerance;
}

}  // namespace

TEST_CASE("LSystem.AlgaeIsFibonacci") {
  LSystem algae = makeSystem("a", {"a -> ab", "b -> a"});
  const char* words[] = {"a", "ab", "aba", "abaab", "abaababa", "abaababaabaab"};
  for (int n = 0; n <= 5; ++n) CHECK(algae.derive(n).str() == words[n]);
  size_t f0 = 1, f1 = 2;
  Word w = algae.derive(1);
  for (int n = 1; n < 20; ++n) {
    REQUIRE(w.size() == f1);
    w = algae.rewrite(w, n);
    size_t f2 = f0 + f1;
    f0 = f1, f1 = f2;
  }
}

TEST_CASE("LSystem.BracketedCounts") {
  Word w = makeSystem("F", {"F -> F[+F]F[-F]F"}).derive(2);
  CHECK(w.count('F') == 25);
  CHECK(w.count('[') == 12);
  CHECK(w.count(']') == 12);
  CHECK(makeSystem("F", {"F -> F[+F]F[-F]F"}).derive(1).str() == "F[+F]F[-F]F");
}

TEST_CASE("LSystem.Figure125Counts") {
  LSystem bush = makeSystem("A", kFigure125);
  CHECK(bush.derive(1).str() == "[&FL!A]/////'[&FL!A]///////'[&FL!A]");
  CHECK(bush.derive(2).count('{') == 3);  // the three L of step 1, rewritten
  uint64_t a = 1, f = 0, s = 0, l = 0;
  for (int n = 1; n <= 7; ++n) {
    uint64_t a2 = 3 * a, f2 = 3 * a + f + s, s2 = f, l2 = 3 * a + s;
    a = a2, f = f2, s = s2, l = l2;
    Word w = bush.derive(n);
    INFO("step " << n);
    CHECK(w.count('A') == a);
    CHECK(w.count('F') == f);
    CHECK(w.count('S') == s);
    CHECK(w.count('L') == l);
  }
  CHECK(a == 2187);
}

TEST_CASE("LSystem.WorkIsBounded") {
  // A word that never grows, rewritten step after step: 16 times the module limit in all.
  DerivationLimits limits;
  limits.maxModules = 100;
  LSystem still = makeSystem("FFFFFFFFFF", {"F -> F"});
  CHECK(still.derive(160, limits).size() == 10);
  try {
    still.derive(161, limits);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "the derivation rewrites more than 1600 modules in all by step 161 (lower 'iterations')");
  }
}

TEST_CASE("LSystem.Parametric") {
  CHECK(makeSystem("A(0)", {"A(x) : x < 3 -> F(x)A(x+1)"}).derive(5).str() == "F(0)F(1)F(2)A(3)");
  // The first production that matches applies; a module of another arity matches none.
  CHECK(makeSystem("A(5)B(1,2)", {"A(x) : x > 4 -> C", "A(x) -> D", "B(x) -> E"}).derive(1).str() ==
        "CB(1,2)");
  CHECK(makeSystem("A(2)", {"A(x) -> F(x*0.5)[+(45)A(x/2)]"}).derive(2).str() ==
        "F(1)[+(45)F(0.5)[+(45)A(0.5)]]");
}

TEST_CASE("LSystem.Conditions") {
  auto value = [](const std::string& text, std::vector<double> args = {}) {
    return Expression::parse(text, 0, text.size(), {"x", "y"}, {{"k", 10}}).evaluate(args.data());
  };
  CHECK(value("1 + 2 * 3") == 7);
  CHECK(value("2 ^ 3 ^ 2") == 512);
  CHECK(value("-2 ^ 2") == -4);
  CHECK(value("x > 1 && !(y == 2)", {2, 3}) == 1);
  CHECK(value("x > 1 && !(y == 2)", {2, 2}) == 0);
  CHECK(value("x <= 1 || y >= k", {2, 10}) == 1);
  CHECK(value("x != y", {1, 1}) == 0);
  CHECK(value("min(x, y) + max(x, y)", {3, 4}) == 7);
  CHECK(value("sin(30)") == Approx(0.5));
  CHECK(value("k * x", {0.5, 0}) == 5);
  CHECK(Expression::parse("k * 2", 0, 5, {}, {{"k", 10}}).constant());
}

TEST_CASE("LSystem.StochasticIsDeterministicForItsSeed") {
  std::vector<std::string> rules = {"F -> A", "F -> B"};
  std::string axiom(10000, 'F');
  Word w1 = makeSystem(axiom, rules, 7, {1, 3}).derive(1), w2 = makeSystem(axiom, rules, 7, {1, 3}).derive(1);
  Word w3 = makeSystem(axiom, rules, 8, {1, 3}).derive(1);
  CHECK(w1.str() == w2.str());
  CHECK(w1.str() != w3.str());
  // Binomial(10000, 1/4): mean 2500, sigma 43.3.
  double a = double(w1.count('A'));
  CHECK(std::abs(a - 2500) < 3 * 43.3);
  CHECK(std::abs(a - 7500) > 50 * 43.3);  // control: the weights the other way round
  CHECK(w1.count('A') + w1.count('B') == 10000);
}

TEST_CASE("LSystem.SyntaxErrors") {
  auto message = [](const std::string& text) {
    try {
      parseProduction(text, {});
    } catch (const SyntaxError& e) {
      return std::to_string(e.offset) + ": " + e.message;
    }
    return std::string("no error");
  };
  CHECK(message("A F") == "0: expected 'predecessor -> successor'");
  CHECK(message("A(x) -> F(y)") ==
        "10: unknown name 'y' (not a parameter of the predecessor nor a constant)");
  CHECK(message("A(x) -> F(x") == "11: expected ')'");
  CHECK(message("A(x,x) -> F") == "4: parameter 'x' is declared twice");
  CHECK(message("A(x) : x > -> F") == "11: expected a number, a name or '('");
  CHECK(message("A -> F(2 3)") == "9: unexpected '3'");
}

TEST_CASE("Timed.SeedExample") {
  std::vector<TimedProduction> p;
  for (const char* text :
       {"(a_r,1) -> (a_l,0)(b_r,0)", "(a_l,1) -> (b_l,0)(a_r,0)", "(b_r,1) -> (a_r,0)", "(b_l,1) -> (a_l,0)"})
    p.push_back(parseTimedProduction(text));
  TimedSystem anabaena(parseTimedWord("(a_r,0)"), p);
  CHECK(timedWordString(anabaena.derive(0.5)) == "(a_r,0.5)");
  CHECK(timedWordString(anabaena.derive(1)) == "(a_r,1)");  // "<": (a_l,0)(b_r,0)
  CHECK(timedWordString(anabaena.derive(2)) == "(a_l,1)(b_r,1)");
  CHECK(timedWordString(anabaena.derive(2.75)) == "(b_l,0.75)(a_r,0.75)(a_r,0.75)");
  CHECK(timedWordString(anabaena.derive(3.5)) == "(a_l,0.5)(a_l,0.5)(b_r,0.5)(a_l,0.5)(b_r,0.5)");
  size_t f0 = 1, f1 = 1;
  for (int t = 1; t <= 15; ++t) {
    CHECK(anabaena.derive(t + 0.5).size() == f1 + f0);  // just past the t-th division
    size_t f2 = f0 + f1;
    f0 = f1, f1 = f2;
  }
  // Turtle symbols are letters without productions.
  CHECK(timedWordString(
            TimedSystem(parseTimedWord("[+(a,0)]"), {parseTimedProduction("(a,2) -> (b,1)")}).derive(3)) ==
        "([,3)(+,3)(b,2)(],3)");
}

TEST_CASE("Timed.LifetimesBelowTheTimesRoundingAreRefused") {
  // (a,1) -> (a,0) divides once a unit of time: at t = 1e17, t - 1 rounds back to t.
  TimedSystem ticking(parseTimedWord("(a,0)"), {parseTimedProduction("(a,1) -> (a,0)")});
  CHECK(timedWordString(ticking.derive(2.5)) == "(a,0.5)");
  try {
    ticking.derive(1e17);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "'a' lives too short a time (1) to be seen at time 1e+17");
  }
  // A tiny lifetime: the divisions, not the letters, reach the limit.
  TimedSystem fast(parseTimedWord("(a,0)"), {parseTimedProduction("(a,1e-6) -> (a,0)")});
  try {
    fast.derive(1, 1000);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "the tDOL-system divides more than 4000 times by time 1 (lower 'time', or lengthen the lifetimes)");
  }
  // An axiom letter at its terminal age divides at once.
  TimedSystem ripe(parseTimedWord("(a,1)"), {parseTimedProduction("(a,1) -> (b,0)")});
  CHECK(timedWordString(ripe.derive(0.5)) == "(b,0.5)");
}

TEST_CASE("Timed.ZeroLifetimeIsRefused") {
  try {
    TimedSystem(parseTimedWord("(a,0)"), {parseTimedProduction("(a,1) -> (a,1)")});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "the production of 'a' gives 'a' the initial age 1, not below its terminal age 1 (its lifetime "
          "must be positive)");
  }
  try {
    parseTimedWord("(a_r,-1)");
    FAIL("no error");
  } catch (const SyntaxError& e) {
    CHECK(e.message == "expected a finite age of at least 0 for 'a_r'");
    CHECK(e.offset == 5);
  }
}

TEST_CASE("Turtle.EndPoints") {
  TurtleSettings t;
  t.angle = 90;
  t.width = 0.2;
  t.widthDecay = 0.5;
  t.instancing = false;
  auto build = [&](const std::string& word) { return interpretWord(parseWord(word, {}), t).pieces[0]; };
  // F+F: up, then left (H towards L = -x).
  PlantPiece p = build("F+F");
  REQUIRE(p.branchCount() == 2);
  CHECK(near(p.branchPoints[0].p, {0, 0, 0}));
  CHECK(near(p.branchPoints[1].p, {0, 1, 0}));
  CHECK(near(p.branchPoints[3].p, {-1, 1, 0}));
  // Pitch down (H towards -U = -z), pitch up, roll then turn, turn around.
  CHECK(near(build("&F").branchPoints[1].p, {0, 0, -1}));
  CHECK(near(build("^F").branchPoints[1].p, {0, 0, 1}));
  CHECK(near(build("\\+F").branchPoints[1].p, {0, 0, 1}));  // roll left: L turns to U = +z, + then to it
  CHECK(near(build("/+F").branchPoints[1].p, {0, 0, -1}));
  CHECK(near(build("|F").branchPoints[1].p, {0, -1, 0}));
  CHECK(near(build("+(45)F(2)").branchPoints[1].p, {-std::sqrt(2.0), std::sqrt(2.0), 0}));
  // Moves without drawing, and brackets.
  PlantPiece q = build("fF[+F]F");
  REQUIRE(q.branchCount() == 3);
  CHECK(near(q.branchPoints[0].p, {0, 1, 0}));
  CHECK(near(q.branchPoints[3].p, {-1, 2, 0}));
  CHECK(near(q.branchPoints[4].p, {0, 2, 0}));
  CHECK(near(q.branchPoints[5].p, {0, 3, 0}));
  // Widths: '!' decays, '!(w)' sets; a branch's end tapers to the next on its axis.
  PlantPiece w = build("F!F!(0.4)[+F]F");
  REQUIRE(w.branchCount() == 4);
  CHECK(w.branchPoints[0].radius == Approx(0.1));
  CHECK(w.branchPoints[1].radius == Approx(0.05));  // tapered to the second branch
  CHECK(w.branchPoints[2].radius == Approx(0.05));
  CHECK(w.branchPoints[3].radius == Approx(0.2));  // tapered to the fourth, the same axis
  CHECK(w.branchPoints[5].radius == Approx(0.2));  // the lateral branch does not taper its parent
  CHECK(w.branchPoints[7].radius == Approx(0.2));
  // The first branch of a lateral axis leaves its parent's end alone.
  PlantPiece lateral = build("F[!(0.4)+F]");
  CHECK(lateral.branchPoints[1].radius == Approx(0.1));
  // F(0) draws nothing.
  CHECK(build("F(0)F").branchCount() == 1);
  // Colours, and a leaf: the unit square as two triangles.
  PlantPiece c = build("F'F''{f+f+f}");
  CHECK(c.branchColor == std::vector<uint32_t>{0, 1});
  REQUIRE(c.leafCount() == 2);
  CHECK(c.leafColor == std::vector<uint32_t>{3, 3});
  double area = 0;
  for (size_t k = 0; k < 2; ++k) {
    const uint32_t* i = &c.leafIndices[3 * k];
    area += 0.5 * length(cross(Vec3d(c.leafPositions[i[1]] - c.leafPositions[i[0]]),
                               Vec3d(c.leafPositions[i[2]] - c.leafPositions[i[0]])));
  }
  CHECK(area == Approx(1.0));
  CHECK(near(c.leafPositions[0], {0, 2, 0}));
  // $ rolls L to the horizontal: after pitching and rolling, L is (-1, 0, 0) again.
  PlantPiece d = build("&(30)\\(40)$+F");
  Vec3d end = Vec3d(d.branchPoints[1].p);
  CHECK(std::abs(end.x + 1) < 1e-5);  // + turned H to L, the horizontal -x
}

TEST_CASE("Turtle.UnbalancedBrackets") {
  auto message = [](const std::string& word) {
    try {
      interpretWord(parseWord(word, {}), TurtleSettings{});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message("F]") == "']' without '[' (module 2)");
  CHECK(message("F[[F]") == "'[' is never closed (module 2)");
  CHECK(message("F}") == "'}' without '{' (module 2)");
  CHECK(message("F{f+f") == "'{' is never closed (a leaf needs its '}')");
  // Numbers the turtle cannot draw with.
  CHECK(message("F(6e29)F(6e29)") == "the turtle leaves the range of floats (module 2)");
  CHECK(message("F!(-1)F") == "a width must be at least 0, got -1 (module 2)");
  CHECK(message("F+(log(0))F") == "'+' has the non-finite parameter -inf (module 2)");
}

TEST_CASE("Turtle.InstancedEqualsFlat") {
  Word word = makeSystem("A", kFigure125).derive(6);
  TurtleSettings t;
  t.step = 0.1;
  t.width = 0.03;
  t.minPrimitives = 64;
  TurtleStats stats;
  PlantGeometry instanced = interpretWord(word, t, &stats);
  t.instancing = false;
  PlantGeometry flat = interpretWord(word, t);
  CHECK(flat.parts.size() == 1);
  CHECK(instanced.parts.size() > 1);
  CHECK(stats.instancedBranches == instanced.parts.size() - 1);
  CHECK(instanced.flattenedBranches() == flat.storedBranches());
  CHECK(instanced.flattenedLeaves() == flat.storedLeaves());
  CHECK(instanced.storedBranches() < flat.storedBranches());
  CHECK(largestDifference(flatBranches(instanced), flatBranches(flat)) < 1e-5f);
  CHECK(largestDifference(flatLeaves(instanced), flatLeaves(flat)) < 1e-5f);
  // A repeated branch smaller than minPrimitives is drawn in place.
  t.instancing = true;
  t.minPrimitives = 1u << 20;
  CHECK(interpretWord(word, t).parts.size() == 1);
}

TEST_CASE("PlantShape.TaperedConeNormal") {
  // A cone from radius 0.5 at the origin to 0 at (0, 1, 0): its side leans by
  // asin(0.5 / 1) = 30 degrees towards the tip, so a ray along -x meets a surface whose
  // normal is (cos 30, sin 30, 0). Control: the other sign of the tilt is 60 degrees off.
  PlantGeometry plant;
  plant.pieces[0].addBranch({0, 0, 0}, 0.5f, {0, 1, 0}, 0.0f, 0);
  PlantShape shape(std::move(plant), Transform(), {}, "cone");
  EmbreeScene scene;
  shape.attach(scene, ~0u);
  scene.commit();
  Ray ray;
  ray.origin = {2, 0.25f, 0};
  ray.direction = {-1, 0, 0};
  ray.tMax = 1e30f;
  RayHit hit;
  REQUIRE(scene.intersect(ray, hit));
  SurfaceHit s = shape.surfaceHit(ray, hit);
  CHECK(s.ng.x == Approx(std::cos(M_PI / 6)).margin(1e-3));
  CHECK(s.ng.y == Approx(0.5).margin(1e-3));
  CHECK(std::abs(s.ng.z) < 1e-3);
  // The hit: the sphere of the base (s = 0, radius 0.5) touches the side at
  // 0.5 (cos 30, sin 30), which is at the ray's height 0.25.
  CHECK(s.p.x == Approx(0.5 * std::cos(M_PI / 6)).margin(1e-3));
  // The part's transform and objectP: a part moved by (3, 0, 0) hits at x + 3 with the
  // same normal, and objectP is in the plant's space.
  PlantGeometry moved;
  moved.pieces.emplace_back();
  moved.pieces[1].addBranch({0, 0, 0}, 0.5f, {0, 1, 0}, 0.0f, 0);
  moved.parts.push_back({1, Transform::translate({3, 0, 0}), 0});
  moved.pieces[0].addBranch({-5, 0, 0}, 0.1f, {-5, 1, 0}, 0.1f, 0);
  PlantShape placed(std::move(moved), Transform::translate({0, 0, 10}), {}, "placed cone");
  EmbreeScene scene2;
  placed.attach(scene2, ~0u);
  scene2.commit();
  ray.origin = {5, 0.25f, 10};
  RayHit hit2;
  REQUIRE(scene2.intersect(ray, hit2));
  SurfaceHit s2 = placed.surfaceHit(ray, hit2);
  CHECK(s2.p.x == Approx(s.p.x + 3).margin(1e-5));
  CHECK(s2.p.z == Approx(10).margin(1e-5));
  CHECK(s2.objectP.x == Approx(s.p.x + 3).margin(1e-5));
  CHECK(std::abs(s2.objectP.z) < 1e-5);
  CHECK(s2.ng.x == Approx(s.ng.x).margin(1e-5));
}

TEST_CASE("FractalTree.Counts") {
  FractalTreeSettings s;
  s.generator = {{{0, 0, 0}, {0, 0.4, 0}, 0, false},
                 {{0, 0.4, 0}, {0.3, 0.8, 0}, 0, true},
                 {{0, 0.4, 0}, {-0.3, 0.8, 0}, 90, true}};
  for (int depth = 0; depth <= 6; ++depth) {
    s.depth = depth;
    // T(0) = 1, T(n) = 1 + 2 T(n-1): 2^(n+1) - 1.
    CHECK(buildFractalTree(s).flattenedBranches() == (uint64_t(1) << (depth + 1)) - 1);
  }
  s.generator[0].replace = true;  // every branch replaced: 3^n
  s.depth = 5;
  CHECK(buildFractalTree(s).flattenedBranches() == 243);
}

TEST_CASE("FractalTree.TipPosition") {
  // One branch at 45 degrees of length sqrt(1/2): each level turns by 45 degrees more and
  // scales by sqrt(1/2). Two levels: along +x, of length 1/2.
  FractalTreeSettings s;
  s.generator = {{{0, 0, 0}, {0.5, 0.5, 0}, 0, true}};
  s.depth = 2;
  s.length = 2;
  s.instancing = false;
  PlantGeometry g = buildFractalTree(s);
  REQUIRE(g.pieces[0].branchCount() == 1);
  CHECK(near(g.pieces[0].branchPoints[0].p, {0, 0, 0}));
  CHECK(near(g.pieces[0].branchPoints[1].p, {1, 0, 0}));
  CHECK(g.pieces[0].branchPoints[0].radius == Approx(0.05 * 0.5));  // radii scale with lengths
  // Roll: the trunk (0,0)-(0,.5) rolled by 90 degrees about +y, replaced, and a side
  // branch (0,.5,0)-(.5,1,0) kept. Level 2's side branch is the side branch through the
  // trunk's similarity: rolled, (.5,1,0) -> (0,1,-.5), halved: it ends at (0,.5,-.25)
  // (without the roll, at (.25,.5,0)); level 1's stays at (.5,1,0), the trunk ends at (0,.25,0).
  s.generator = {{{0, 0, 0}, {0, 0.5, 0}, 90, true}, {{0, 0.5, 0}, {0.5, 1, 0}, 0, false}};
  s.length = 1;
  s.depth = 2;
  g = buildFractalTree(s);
  std::vector<Vec3d> ends;
  for (size_t k = 0; k < g.pieces[0].branchCount(); ++k)
    ends.push_back(Vec3d(g.pieces[0].branchPoints[2 * k + 1].p));
  auto has = [&](Vec3d p) {
    return std::any_of(ends.begin(), ends.end(), [&](const Vec3d& e) { return length(e - p) < 1e-6; });
  };
  CHECK(ends.size() == 3);
  CHECK(has({0, 0.5, -0.25}));
  CHECK(!has({0.25, 0.5, 0}));
  CHECK(has({0.5, 1, 0}));
  CHECK(has({0, 0.25, 0}));
}

TEST_CASE("FractalTree.InstancedEqualsFlat") {
  FractalTreeSettings s;
  s.generator = {{{0, 0, 0}, {0, 0.45, 0}, 0, false},
                 {{0, 0.45, 0}, {0.25, 0.85, 0.05}, 30, true},
                 {{0, 0.45, 0}, {-0.2, 0.8, 0.2}, 120, true},
                 {{0, 0.45, 0}, {0.05, 0.9, -0.25}, 250, true}};
  s.depth = 6;
  s.leafSize = 0.3;
  s.minPrimitives = 0;
  PlantGeometry instanced = buildFractalTree(s);
  s.instancing = false;
  PlantGeometry flat = buildFractalTree(s);
  CHECK(instanced.parts.size() == 1 + 27);  // the 3^3 branches of level 3 place the depth-3 piece
  CHECK(instanced.flattenedBranches() == flat.storedBranches());
  CHECK(instanced.storedBranches() < flat.storedBranches() / 4);
  CHECK(largestDifference(flatBranches(instanced), flatBranches(flat)) < 1e-5f);
  CHECK(largestDifference(flatLeaves(instanced), flatLeaves(flat)) < 1e-5f);
  // The piece grows until it is worth placing: 3 levels hold 40 branches + 54 leaf
  // triangles, 4 levels 121 + 162, 5 levels 364 + 486 (placed 3 times); 6 would be the
  // whole tree, drawn flat.
  s.instancing = true;
  s.minPrimitives = 500;
  CHECK(buildFractalTree(s).parts.size() == 1 + 3);
  s.minPrimitives = 2000;
  CHECK(buildFractalTree(s).parts.size() == 1);
}
