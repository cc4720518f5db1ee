// The subdiv plugin (OpenSubdiv: Bfr adaptive tessellation and Far uniform levels, into
// Embree triangles) against Embree's own Catmull-Clark geometry (RTC_GEOMETRY_TYPE_SUBDIVISION
// in a raw Embree scene, uniform tessellation rate per edge), on the 26-vertex creased cage of
// scenes/subdiv.json (valence-3 corners, an infinitely sharp crease loop). Same rays for all
// (a 320 x 240 pinhole view), one thread, median of 5 passes of rtcIntersect1 (no shading).
// Distance: |t - t_ref| along each ray that both hit, the reference being Embree's surface at
// rate 64; `miss` counts rays whose hit/miss differs from it. Prints a table; the last line is
// one JSON object.
//
//   lancer_bench_subdiv [--quick]
#include <embree3/rtcore.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/geometry/shape.h"
#include "core/plugin/build_context.h"

using namespace lancer;

namespace {

// The cage: the cube [-1,1]^3 with each face split 2 x 2, and the 8 edges around its top face
// (y = 1) infinitely sharp.
const char* kVertices = R"([[-1,-1,-1],[-1,-1,0],[-1,-1,1],[-1,0,-1],[-1,0,0],[-1,0,1],[-1,1,-1],[-1,1,0],[-1,1,1],
  [0,-1,-1],[0,-1,0],[0,-1,1],[0,0,-1],[0,0,1],[0,1,-1],[0,1,0],[0,1,1],[1,-1,-1],[1,-1,0],[1,-1,1],[1,0,-1],[1,0,0],
  [1,0,1],[1,1,-1],[1,1,0],[1,1,1]])";
const char* kFaces = R"([[1,4,3,0],[2,5,4,1],[4,7,6,3],[5,8,7,4],[17,20,21,18],[18,21,22,19],[20,23,24,21],
  [21,24,25,22],[0,9,10,1],[1,10,11,2],[9,17,18,10],[10,18,19,11],[7,15,14,6],[8,16,15,7],[15,24,23,14],[16,25,24,15],
  [3,12,9,0],[6,14,12,3],[12,20,17,9],[14,23,20,12],[2,11,13,5],[5,13,16,8],[11,19,22,13],[13,22,25,16]])";
const char* kCreases = R"([[6,14,"infinite"],[14,23,"infinite"],[23,24,"infinite"],[24,25,"infinite"],
  [25,16,"infinite"],[16,8,"infinite"],[8,7,"infinite"],[7,6,"infinite"]])";

struct Row {
  explicit Row(std::string m = "", double p = 0) : method(std::move(m)), param(p) {}
  std::string method;
  double param = 0;
  std::string size;
  double buildMs = 0, nsPerRay = 0;
  int hits = 0, mismatches = 0;
  double meanDist = 0, maxDist = 0;
};

std::vector<Ray> cameraRays(int width, int height) {
  Vec3d eye{3.0, 2.6, 4.2}, at{0, 0, 0}, up{0, 1, 0};
  Vec3d w = normalize(at - eye), r = normalize(cross(w, up)), u = cross(r, w);
  double half = std::tan(40.0 * M_PI / 360.0);
  std::vector<Ray> rays;
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      double x = (2 * (i + 0.5) / width - 1) * half * width / height, y = (1 - 2 * (j + 0.5) / height) * half;
      Ray ray;
      ray.origin = Vec3f(eye);
      ray.direction = Vec3f(normalize(w + r * x + u * y));
      rays.push_back(ray);
    }
  return rays;
}

// t of the closest hit per ray (negative: miss), median ns per ray over `repeats` passes.
template <typename Trace>
double timeRays(const std::vector<Ray>& rays, int repeats, Trace trace, std::vector<float>& t) {
  std::vector<double> times;
  t.assign(rays.size(), -1);
  for (int rep = 0; rep < repeats; ++rep) {
    auto start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < rays.size(); ++i) t[i] = trace(rays[i]);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2] / double(rays.size()) * 1e9;
}

void compare(const std::vector<float>& t, const std::vector<float>& ref, Row& row) {
  double sum = 0;
  int both = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    row.hits += t[i] >= 0;
    if ((t[i] >= 0) != (ref[i] >= 0)) ++row.mismatches;
    if (t[i] < 0 || ref[i] < 0) continue;
    double d = std::abs(double(t[i]) - ref[i]);
    sum += d, ++both;
    row.maxDist = std::max(row.maxDist, d);
  }
  row.meanDist = both ? sum / both : 0;
}

// Embree's own subdivision surface of the cage at a uniform edge tessellation rate.
struct EmbreeSubdiv {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  explicit EmbreeSubdiv(float rate) {
    Json v = Json::parse(kVertices), f = Json::parse(kFaces), c = Json::parse(kCreases);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SUBDIVISION);
    auto* pos = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), v.size() + 1));
    for (size_t i = 0; i < v.size(); ++i)
      for (int k = 0; k < 3; ++k) pos[3 * i + k] = v[i][k].get<float>();
    auto* faces = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_FACE, 0, RTC_FORMAT_UINT, sizeof(unsigned), f.size()));
    std::vector<unsigned> indices;
    for (size_t i = 0; i < f.size(); ++i) {
      faces[i] = unsigned(f[i].size());
      for (const Json& k : f[i]) indices.push_back(k.get<unsigned>());
    }
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT, sizeof(unsigned), indices.size()));
    std::memcpy(idx, indices.data(), indices.size() * sizeof(unsigned));
    auto* ci = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_EDGE_CREASE_INDEX, 0,
                                                              RTC_FORMAT_UINT2, 2 * sizeof(unsigned), c.size()));
    auto* cw = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_EDGE_CREASE_WEIGHT, 0, RTC_FORMAT_FLOAT, sizeof(float), c.size()));
    for (size_t i = 0; i < c.size(); ++i) {
      ci[2 * i] = c[i][0].get<unsigned>();
      ci[2 * i + 1] = c[i][1].get<unsigned>();
      cw[i] = std::numeric_limits<float>::infinity();  // Embree: inf is infinitely sharp
    }
    rtcSetGeometryTessellationRate(g, rate);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  ~EmbreeSubdiv() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  float trace(const Ray& ray) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = ray.origin.x, rh.ray.org_y = ray.origin.y, rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.direction.x, rh.ray.dir_y = ray.direction.y, rh.ray.dir_z = ray.direction.z;
    rh.ray.tnear = 0, rh.ray.tfar = std::numeric_limits<float>::infinity(), rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : rh.ray.tfar;
  }
};

}  // namespace

int main(int argc, char** argv) {
  bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int threads = 1, repeats = quick ? 1 : 5, width = quick ? 160 : 320, height = quick ? 120 : 240;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  std::vector<Ray> rays = cameraRays(width, height);
  BuildContext context("bench", LANCER_SOURCE_DIR);
  std::vector<Row> rows;
  std::vector<float> reference, t;

  auto seconds = [](auto start) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto embreeRow = [&](float rate, Row& row) {
    auto start = std::chrono::steady_clock::now();
    EmbreeSubdiv e(rate);
    row.buildMs = seconds(start) * 1e3;
    row.size = "rate " + std::to_string(int(rate)) + " per edge";
    row.nsPerRay = timeRays(rays, repeats, [&](const Ray& r) { return e.trace(r); }, t);
  };
  {
    Row ignored;
    embreeRow(64, ignored);
    reference = t;
  }
  for (float rate : {2.f, 4.f, 8.f, 16.f, 32.f, 64.f}) {
    Row row{"embree_subdiv", rate};
    embreeRow(rate, row);
    compare(t, reference, row);
    rows.push_back(row);
  }
  auto oursRow = [&](const std::string& method, double param, const std::string& options) {
    Row row{method, param};
    std::string text = std::string(R"({"type": "subdiv", "vertices": )") + kVertices + ", \"faces\": " + kFaces +
                       ", \"creases\": " + kCreases + ", " + options + "}";
    auto start = std::chrono::steady_clock::now();
    auto shape = context.create<Shape>(TypeCategory::Shape, Params(Json::parse(text), "bench", "subdiv"));
    EmbreeScene scene;
    shape->attach(scene, kCameraRayMask);
    scene.commit();
    row.buildMs = seconds(start) * 1e3;
    std::string d = shape->describe();
    row.size = d.substr(d.rfind(", ") + 2, d.size() - d.rfind(", ") - 3);
    row.nsPerRay = timeRays(rays, repeats, [&](const Ray& r) {
      RayHit h;
      return scene.intersect(r, h) ? h.t : -1.0f;
    }, t);
    compare(t, reference, row);
    rows.push_back(row);
  };
  oursRow("warm-up", 1, R"("mode": "adaptive", "tessellation_rate": 1)");  // loads the plugin: not timed
  rows.pop_back();
  for (int rate : {2, 4, 8, 16, 32, 64})
    oursRow("subdiv_adaptive", rate, R"("mode": "adaptive", "tessellation_rate": )" + std::to_string(rate));
  for (int level : {1, 2, 3, 4, 5, 6})
    oursRow("subdiv_uniform", level, R"("mode": "uniform", "level": )" + std::to_string(level));

  std::printf("creased 26-vertex cage: %zu camera rays (%dx%d), %d thread, median of %d passes (rtcIntersect1 only)\n",
              rays.size(), width, height, threads, repeats);
  std::printf("reference: Embree RTC_GEOMETRY_TYPE_SUBDIVISION at tessellation rate 64\n");
  std::printf("%-16s %6s %-22s %9s %9s %6s %5s %10s %10s\n", "method", "param", "size", "build ms", "ns/ray", "hits",
              "miss", "mean |dt|", "max |dt|");
  for (const Row& r : rows)
    std::printf("%-16s %6g %-22s %9.2f %9.1f %6d %5d %10.3g %10.3g\n", r.method.c_str(), r.param, r.size.c_str(),
                r.buildMs, r.nsPerRay, r.hits, r.mismatches, r.meanDist, r.maxDist);
  std::printf("{\"benchmark\": \"subdiv_vs_embree\", \"rays\": %zu, \"threads\": %d, \"repeats\": %d, \"rows\": [",
              rays.size(), threads, repeats);
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::printf("%s{\"method\": \"%s\", \"param\": %g, \"size\": \"%s\", \"build_ms\": %.3f, \"ns_per_ray\": %.2f, "
                "\"hits\": %d, \"mismatches\": %d, \"mean_dt\": %.4g, \"max_dt\": %.4g}",
                i ? ", " : "", r.method.c_str(), r.param, r.size.c_str(), r.buildMs, r.nsPerRay, r.hits, r.mismatches,
                r.meanDist, r.maxDist);
  }
  std::printf("]}\n");
}
