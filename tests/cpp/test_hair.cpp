// The hair plugin's strands (plugins/hair): the `.hair` and `.strands` readers, the groom,
// the shape "hair" on Embree curves, and the seed's Kajiya-Kay shading.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/materials/material.h"
#include "plugins/hair/groom.h"
#include "plugins/hair/strand_files.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

namespace fs = std::filesystem;

// A folder of this process's own (ctest runs the cases as parallel processes).
fs::path scratch() {
  static fs::path dir = [] {
    fs::path d = fs::path(LANCER_BINARY_DIR) / ("test-hair-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Little-endian bytes, written independently of the plugin's reader.
struct Bytes {
  std::string data;
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) data.push_back(char((v >> (8 * i)) & 0xff));
  }
  void u16(uint16_t v) {
    data.push_back(char(v & 0xff));
    data.push_back(char(v >> 8));
  }
  void f32(float f) {
    uint32_t v;
    std::memcpy(&v, &f, 4);
    u32(v);
  }
};

// A `.hair` file as Cem Yuksel's format lays it out: `strands` of `segments` each, every
// array present when `all`, else points only with the header's defaults.
std::string hairFile(const std::vector<uint16_t>& segments, const std::vector<Vec3f>& points, bool all,
                     float defaultThickness = 0.02f) {
  Bytes b;
  b.data = "HAIR";
  uint32_t flags = all ? 0x1f : 0x2;
  b.u32(uint32_t(segments.size()));
  b.u32(uint32_t(points.size()));
  b.u32(flags);
  b.u32(segments.empty() ? 0 : segments[0]);
  b.f32(defaultThickness);
  b.f32(0.25f);
  b.f32(0.6f), b.f32(0.4f), b.f32(0.2f);
  b.data.append(88, '\0');
  REQUIRE(b.data.size() == 128);
  if (all)
    for (uint16_t s : segments) b.u16(s);
  for (const Vec3f& p : points) b.f32(p.x), b.f32(p.y), b.f32(p.z);
  if (all) {
    for (size_t i = 0; i < points.size(); ++i) b.f32(0.01f * float(i + 1));  // thickness (a diameter)
    for (size_t i = 0; i < points.size(); ++i) b.f32(0.5f);                  // transparency
    for (size_t i = 0; i < points.size(); ++i) b.f32(0.1f * float(i)), b.f32(0.2f), b.f32(0.3f);
  }
  return b.data;
}

std::string writeFile(const std::string& name, const std::string& bytes) {
  fs::path path = scratch() / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}

// Two strands: one of 2 segments, one of 3, along +x at y = 0 and y = 1.
std::vector<Vec3f> twoStrands() {
  return {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}, {3, 1, 0}};
}

}  // namespace

TEST_CASE("HairFile.ReadsEveryArray") {
  hair::Strands s = hair::readHairFile(hairFile({2, 3}, twoStrands(), true), "a.hair");
  REQUIRE(s.counts == std::vector<uint32_t>{3, 4});
  REQUIRE(s.points.size() == 7);
  REQUIRE(s.points[5] == Vec3f(2, 1, 0));
  REQUIRE(s.radii.size() == 7);
  REQUIRE(s.radii[3] == Approx(0.02f));  // thickness 0.04 is a diameter
  REQUIRE(s.transparency[6] == 0.5f);
  REQUIRE(s.colors[4].x == Approx(0.4f));
  // Points only: the header's defaults.
  std::vector<Vec3f> three = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  hair::Strands d = hair::readHairFile(hairFile({2, 2}, three, false), "b.hair");
  REQUIRE(d.counts == std::vector<uint32_t>{3, 3});
  REQUIRE(d.radii.empty());
  REQUIRE(d.defaultRadius == Approx(0.01f));
  REQUIRE(d.defaultTransparency == 0.25f);
  REQUIRE(d.hasDefaultColor);
  REQUIRE(d.defaultColor.y == Approx(0.4f));
}

TEST_CASE("HairFile.Errors") {
  std::string good = hairFile({2, 3}, twoStrands(), true);
  auto message = [](const std::string& bytes) {
    try {
      hair::readHairFile(bytes, "h.hair");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  REQUIRE(message(good) == "no error");  // the control
  REQUIRE(message(good.substr(0, 100)) == "h.hair: truncated: the header needs 128 bytes, the file has 100");
  REQUIRE(message(good.substr(0, good.size() - 4)) ==
          "h.hair: truncated: its header announces 228 bytes of arrays, the file has 224 after the header");
  REQUIRE(message(good + "x") == "h.hair: has 1 byte after the arrays its header announces");
  REQUIRE(message("HAIX" + good.substr(4)) == "h.hair: not a .hair file (it does not begin with \"HAIR\")");
  REQUIRE(message(hairFile({}, {}, true)) == "h.hair: has no strands");
  REQUIRE(message(hairFile({2, 2}, twoStrands(), true).substr(0, 128) + std::string(4 + 7 * 32, '\0')) ==
          "h.hair: strand 0 has 0 segments");
  // Segments that do not add up to the points.
  std::string wrong = good;
  wrong[128] = 3;  // strand 0: 3 segments
  REQUIRE(message(wrong) == "h.hair: its strands' segments add up to 8 points, its header says 7");
  // A negative thickness (point 2's, a float at its place in the thickness array).
  std::string negative = good;
  float minus = -0.5f;
  std::memcpy(&negative[128 + 4 + 7 * 12 + 2 * 4], &minus, 4);
  REQUIRE(message(negative) == "h.hair: the thickness of point 2 is -0.500000 (it must be finite and >= 0)");
  // More strands than half the points, without a segments array (fuzz_hair: 671 million
  // strands in a 308-byte file were allocated before the sum was checked).
  std::string many = hairFile({2, 2}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0}}, false);
  REQUIRE(message(many) == "no error");  // the control: 2 strands of 2 segments, 6 points
  many[4] = 4;                           // 4 strands
  REQUIRE(message(many) == "h.hair: its header says 4 strands and 6 points: a strand needs at least 2");
}

TEST_CASE("HairFile.StrandsFormat") {
  Bytes b;
  b.data = "LSTRAND1";
  b.u32(1), b.u32(3), b.u32(3);
  b.u32(3);
  for (int i = 0; i < 3; ++i) b.f32(float(i)), b.f32(0), b.f32(0);
  for (int i = 0; i < 3; ++i) b.f32(0.1f);
  for (int i = 0; i < 3; ++i) b.f32(1), b.f32(0.5f), b.f32(0);
  hair::Strands s = hair::readStrandsFile(b.data, "s.strands");
  REQUIRE(s.counts == std::vector<uint32_t>{3});
  REQUIRE(s.radii[1] == 0.1f);  // a radius, not a diameter
  REQUIRE(s.colors[2].y == 0.5f);
  REQUIRE_THROWS_WITH(
      hair::readStrandsFile(b.data.substr(0, 30), "s.strands"),
      "s.strands: truncated: its header announces 88 bytes of arrays, the file has 10 after the header");
}

TEST_CASE("Hair.ShapeFromFileAndItsErrors") {
  std::string file = writeFile("two.hair", hairFile({2, 3}, twoStrands(), true));
  auto shape = test::build<Shape>(TypeCategory::Shape, {{"type", "hair"}, {"file", file}});
  REQUIRE(shape->describe() == "hair: 2 strands, 5 round catmull_rom segments, from '" + file + "'");
  // Per-point colour, interpolated along segment 3 (points 4 and 5 of the file).
  Color c;
  REQUIRE(shape->attribute("color", 3, Vec2f(0.5f, 0), c));
  REQUIRE(c.x == Approx(0.45f));
  REQUIRE_FALSE(shape->attribute("colour", 3, Vec2f(0.5f, 0), c));

  std::string prefix = "test: x.file: " + file;
  auto bad = [&](Json extra) {
    Json j = {{"type", "hair"}, {"file", file}};
    j.update(extra);
    test::build<Shape>(TypeCategory::Shape, j);
  };
  REQUIRE_THROWS_WITH(bad({{"radius", -1}}), "test: x.radius: expected a non-negative number, got -1");
  REQUIRE_THROWS_WITH(
      bad({{"curve", "normal_oriented"}}),
      "test: x.curve: hair takes 'round' or 'flat' curves (normal_oriented needs normals, which "
      "strands lack)");
  REQUIRE_THROWS_WITH(test::build<Shape>(TypeCategory::Shape, {{"type", "hair"}}),
                      "test: x.file: give either 'file' (a .hair or .strands file) or 'groom'");
  std::string truncated = writeFile("cut.hair", hairFile({2, 3}, twoStrands(), true).substr(0, 140));
  REQUIRE_THROWS_WITH(
      test::build<Shape>(TypeCategory::Shape, {{"type", "hair"}, {"file", truncated}}),
      "test: x.file: " + truncated +
          ": truncated: its header announces 228 bytes of arrays, the file has 12 after the header");
  // Points without thickness, and no radius key.
  std::vector<Vec3f> three = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  std::string thin = writeFile("thin.hair", hairFile({2}, three, false, 0.0f));
  REQUIRE_THROWS_WITH(test::build<Shape>(TypeCategory::Shape, {{"type", "hair"}, {"file", thin}}),
                      "test: x.radius: the strands have no thickness: give 'radius', or 'root_radius' and "
                      "'tip_radius'");
}

// A straight strand of equally spaced collinear points is a straight tube in every basis
// (Catmull-Rom with duplicated ends, the B-spline with phantom ends and the Bezier
// conversion all reproduce a line, linearly parameterised): a ray from +z at offset s
// across it hits at z = sqrt(r^2 - s^2), with tangent +x and h = s / r.
TEST_CASE("Hair.CurveHitsMatchAStraightTube") {
  const float r = 0.1f;
  for (const char* basis : {"catmull_rom", "bspline", "bezier", "linear"}) {
    INFO(basis);
    std::vector<Vec3f> points = {{-2, 0, 0}, {-1, 0, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    std::string file = writeFile(std::string("line_") + basis + ".hair", hairFile({4}, points, false, 2 * r));
    test::AttachedShape a = test::attach(Json({{"type", "hair"}, {"file", file}, {"basis", basis}}).dump());
    for (float x : {-1.7f, -0.3f, 0.45f, 1.6f})
      for (float s : {-0.08f, -0.03f, 0.0f, 0.05f, 0.09f}) {
        test::Hit h = test::trace(
            *a.embree, [&](uint32_t) -> const Shape& { return *a.shape; }, Vec3f(x, s, 5), Vec3f(0, 0, -1), 0,
            ~0u);
        REQUIRE(h.hit);
        float z = std::sqrt(r * r - s * s);
        REQUIRE(h.s.p.z == Approx(z).margin(2e-5));
        REQUIRE(h.t == Approx(5 - z).margin(2e-5));
        Vec3f t = normalize(h.s.dpdu);
        REQUIRE(t.x == Approx(1).margin(1e-5));
        REQUIRE(std::abs(h.s.uv.y) == Approx(std::abs(s) / r).margin(1e-3));
        REQUIRE(h.s.ng.z == Approx(z / r).margin(1e-3));
      }
    // Beyond the ends (x = 2 + r): nothing. The control: the same ray at x = 1.9 hits.
    auto at = [&](float x) {
      return test::trace(
                 *a.embree, [&](uint32_t) -> const Shape& { return *a.shape; }, Vec3f(x, 0, 5),
                 Vec3f(0, 0, -1), 0, ~0u)
          .hit;
    };
    REQUIRE(at(1.9f));
    REQUIRE_FALSE(at(2.0f + 2 * r));
  }
}

// A ray from inside a round strand (its centre line) leaves without a hit: round curves are
// one-sided (EmbreeScene::addCurves' filter), so rays leaving a strand never meet its own
// back wall. The control: rays from outside hit the near wall.
TEST_CASE("Hair.RoundCurvesAreOneSided") {
  std::vector<Vec3f> points = {{-2, 0, 0}, {-1, 0, 0}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  std::string file = writeFile("one_sided.hair", hairFile({4}, points, false, 0.2f));
  test::AttachedShape a = test::attach(Json({{"type", "hair"}, {"file", file}}).dump());
  auto hits = [&](Vec3f o, Vec3f d) {
    return test::trace(
               *a.embree, [&](uint32_t) -> const Shape& { return *a.shape; }, o, d, 0, ~0u)
        .hit;
  };
  REQUIRE_FALSE(hits(Vec3f(0.3f, 0, 0), normalize(Vec3f(0.2f, 0.5f, 1))));
  REQUIRE_FALSE(hits(Vec3f(0.3f, 0, 0), Vec3f(0, -1, 0)));
  REQUIRE_FALSE(hits(Vec3f(0.3f, 0.05f, 0.02f), Vec3f(0, 0, 1)));
  REQUIRE(hits(Vec3f(0.3f, 0, 3), Vec3f(0, 0, -1)));
  REQUIRE(hits(Vec3f(0.3f, -3, 0), Vec3f(0, 1, 0)));
}

// A taper is linear along the strand in every basis: the radius is interpolated like the
// points, so on a straight strand of equally spaced points it is the same affine function
// of x. (The control: converting to Bezier with the tangents' radii clamped at 0, as a first
// version did, gives 0.171 instead of 0.175 at x = 0.5: tried.)
TEST_CASE("Hair.TaperAndFlatRibbons") {
  std::vector<Vec3f> points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
  std::string file = writeFile("taper.hair", hairFile({4}, points, false, 0.0f));
  for (const char* basis : {"catmull_rom", "bezier"}) {
    INFO(basis);
    test::AttachedShape a = test::attach(Json({{"type", "hair"},
                                               {"file", file},
                                               {"root_radius", 0.2},
                                               {"tip_radius", 0.0},
                                               {"curve", "flat"},
                                               {"basis", basis}})
                                             .dump());
    auto width = [&](float x) {
      // The ribbon's half-width at x: bisect the offset at which the ray from +z misses.
      float lo = 0, hi = 0.3f;
      for (int i = 0; i < 30; ++i) {
        float mid = 0.5f * (lo + hi);
        bool hit = test::trace(
                       *a.embree, [&](uint32_t) -> const Shape& { return *a.shape; }, Vec3f(x, mid, 5),
                       Vec3f(0, 0, -1), 0, ~0u)
                       .hit;
        (hit ? lo : hi) = mid;
      }
      return lo;
    };
    // 0.175 an eighth of the way (0.2 at the root), 0.1 halfway, 0.0875 at x = 2.25, 0.05 at
    // three quarters. (At x = 0 itself Embree's flat Bezier ribbon ends a little short.)
    REQUIRE(width(0.5f) == Approx(0.175f).margin(2e-3));
    REQUIRE(width(2.0f) == Approx(0.1f).margin(2e-3));
    REQUIRE(width(2.25f) == Approx(0.0875f).margin(2e-3));
    REQUIRE(width(3.0f) == Approx(0.05f).margin(2e-3));
  }
}

// The seed's H for one light, by hand: T = +x, the light at theta = 60 degrees from T,
// the eye on the mirror cone (phi = 120 degrees): sin(theta) = 0.866, cos^n(...) = 1.
TEST_CASE("KajiyaKay.MatchesTheSeedsFormula") {
  auto m = test::build<Material>(TypeCategory::Material,
                                 test::json(R"({"type": "kajiya_kay", "kd": [0.5, 0.4, 0.3], "ks": 0.2,
                                                "shininess": 10})"));
  REQUIRE(m->fiber);
  ShadingContext sc;
  sc.n = sc.ng = Vec3f(0, 0, 1);
  sc.texture.dpdu = Vec3f(3, 0, 0);  // not unit: the material normalises it
  auto dir = [](float degreesFromX, float around) {
    float t = radians(degreesFromX), a = radians(around);
    return Vec3f(std::cos(t), std::sin(t) * std::cos(a), std::sin(t) * std::sin(a));
  };
  Vec3f wi = dir(60, 70);
  sc.wo = dir(120, 20);
  float cosN = std::abs(wi.z);
  Color h = m->brdf(sc, wi) * cosN;
  float sin60 = std::sqrt(3.0f) / 2;
  REQUIRE(h.x == Approx((0.5f * sin60 + 0.2f) / kPi).epsilon(1e-5));
  REQUIRE(h.z == Approx((0.3f * sin60 + 0.2f) / kPi).epsilon(1e-5));
  // Off the cone by 20 degrees (phi = 100): cos^10(-20 degrees) = 0.5375.
  sc.wo = dir(100, 20);
  h = m->brdf(sc, wi) * cosN;
  REQUIRE(h.x ==
          Approx((0.5f * sin60 + 0.2f * std::pow(std::cos(radians(20.0f)), 10.0f)) / kPi).epsilon(1e-5));
  // The highlight has one side: phi = 20 degrees puts the eye 100 degrees off the cone.
  sc.wo = dir(20, 20);
  h = m->brdf(sc, wi) * cosN;
  REQUIRE(h.x == Approx(0.5f * sin60 / kPi).epsilon(1e-5));
  // Lit from behind the normal as well (a fibre), and the same under path.
  Vec3f behind(wi.x, wi.y, -wi.z);
  REQUIRE(m->brdf(sc, behind).x * cosN == Approx(h.x).epsilon(1e-5));
  REQUIRE(m->eval(sc, behind).x == m->brdf(sc, behind).x);
  REQUIRE(m->pdf(sc, behind) == Approx(0.25f / kPi));
  // The diffuse term alone returns K_D pi of a uniform unit environment (not
  // energy-conserving, as documented): the mean sampled weight, with ks = 0.
  auto diffuseOnly = test::build<Material>(TypeCategory::Material,
                                           test::json(R"({"type": "kajiya_kay", "kd": 0.2, "ks": 0})"));
  double sum = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    SampleStream rng(3, uint64_t(i), 0);
    BsdfSample bs;
    float u1 = rng.next1D();  // drawn in order: not as arguments
    Vec2f u2 = rng.next2D();
    if (diffuseOnly->sample(sc, u1, u2, bs)) sum += bs.weight.x;
  }
  REQUIRE(sum / n == Approx(0.2 * M_PI).epsilon(0.01));
}

TEST_CASE("Groom.CountsLengthsAndDeterminism") {
  BuildContext context("test", LANCER_SOURCE_DIR);
  auto grow = [&](const char* text, std::string* description = nullptr) {
    return hair::growGroom(Params(Json::parse(text), "test", "groom"), context, description);
  };
  const char* base =
      R"({"surface": {"type": "quad", "corner": [0, 0, 0], "edge_u": [2, 0, 0], "edge_v": [0, 0, 1]},
                         "count": 3000, "length": 0.1, "length_variation": 0.2, "triangle_variation": 0,
                         "deviation": 0, "droop": 0, "segments": 8, "seed": 4})";
  std::string description;
  hair::Strands s = grow(base, &description);
  REQUIRE(s.strandCount() == 3000);
  REQUIRE(s.points.size() == 3000 * 9);
  REQUIRE(description == "groom 'straight' of 3000 strands on quad");
  // Straight strands (no waves, curls, droop): each polyline is as long as its length,
  // uniform in [0.08, 0.12].
  double mean = 0, lo = 1, hi = 0;
  for (size_t k = 0; k < 3000; ++k) {
    double len = 0;
    for (int i = 1; i <= 8; ++i) len += length(s.points[k * 9 + i] - s.points[k * 9 + i - 1]);
    mean += len / 3000;
    lo = std::min(lo, len), hi = std::max(hi, len);
    REQUIRE(s.points[k * 9].y == Approx(0).margin(1e-6));  // roots on the quad
  }
  REQUIRE(mean == Approx(0.1).epsilon(0.01));
  REQUIRE(lo >= 0.08 - 1e-6);
  REQUIRE(hi <= 0.12 + 1e-6);
  REQUIRE(lo < 0.081);
  REQUIRE(hi > 0.119);
  // Deterministic for a seed; another seed moves every root.
  hair::Strands again = grow(base);
  REQUIRE(again.points == s.points);
  std::string other = base;
  other.replace(other.find("\"seed\": 4"), 9, "\"seed\": 5");
  REQUIRE(grow(other.c_str()).points[0] != s.points[0]);
  // density: strands per unit area (the quad's area is 2).
  std::string dense = base;
  dense.replace(dense.find("\"count\": 3000"), 13, "\"density\": 700");
  REQUIRE(grow(dense.c_str()).strandCount() == 1400);
}

TEST_CASE("Groom.DensityTextureAndErrors") {
  BuildContext context("test", LANCER_SOURCE_DIR);
  auto checker = test::build<Texture>(
      TypeCategory::Texture, test::json(R"({"type": "checker", "color1": 1, "color2": 0, "scale": 2})"));
  context.setTexture("half", checker.get());
  auto grow = [&](const std::string& text) {
    return hair::growGroom(Params(Json::parse(text), "test", "groom"), context, nullptr);
  };
  std::string quad =
      R"("surface": {"type": "quad", "corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]})";
  // 2 x 2 checker squares over (u, v): roots only where it is 1 (u and v both below or both
  // above 1/2). The control: without the texture, about half the roots fall in the others.
  auto inWhite = [](const Vec3f& p) { return (p.x < 0.5f) == (p.z < 0.5f); };
  hair::Strands textured = grow("{" + quad + R"(, "count": 2000, "density_texture": "half", "segments": 1})");
  hair::Strands plain = grow("{" + quad + R"(, "count": 2000, "segments": 1})");
  int white = 0, plainWhite = 0;
  for (size_t k = 0; k < 2000; ++k) {
    white += inWhite(textured.points[2 * k]);
    plainWhite += inWhite(plain.points[2 * k]);
  }
  REQUIRE(white == 2000);
  REQUIRE(plainWhite == Approx(1000).margin(100));

  REQUIRE_THROWS_WITH(grow("{" + quad + R"(, "count": 0})"),
                      "test: groom.count: expected a positive number, got 0");
  REQUIRE_THROWS_WITH(
      grow("{" + quad + "}"),
      "test: groom.count: give either 'count' (strands) or 'density' (strands per unit area)");
  REQUIRE_THROWS_WITH(grow("{" + quad + R"(, "count": 10, "density_texture": "missing"})"),
                      Catch::StartsWith("test: groom.density_texture: unknown texture 'missing'"));
  REQUIRE_THROWS_WITH(
      grow(R"({"surface": {"type": "sphere", "center": [0, 0, 0], "radius": 1}, "count": 10})"),
      Catch::StartsWith("test: groom.surface: a groom grows on a triangle mesh"));
}
