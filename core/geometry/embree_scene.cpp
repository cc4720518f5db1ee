#include "core/geometry/embree_scene.h"

#include <atomic>
#include <cstring>
#include <string>

#include "core/error.h"
#include "core/math/transform.h"

namespace lancer {

// One Embree device, shared by a scene and its prototypes: the first error Embree
// reported on it, and its memory monitor's count.
struct EmbreeScene::Device {
  RTCDevice handle = nullptr;
  std::string lastError;
  std::atomic<int64_t> bytes{0}, peakBytes{0};
  ~Device() {
    if (handle) rtcReleaseDevice(handle);
  }
};

namespace {

// Embree calls this from inside its C code, where no exception may pass: keep the
// message, and commit() turns it into an Error.
void recordEmbreeError(void* userPtr, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  auto* last = static_cast<std::string*>(userPtr);
  if (last->empty()) *last = message ? message : "unknown error";
}

// Embree's memory monitor: called (from any thread) before each allocation with its
// size and after each release with minus its size. Never refuses.
template <typename DeviceT>
bool countEmbreeMemory(void* userPtr, ssize_t bytes, bool) {
  auto* device = static_cast<DeviceT*>(userPtr);
  int64_t now = device->bytes.fetch_add(bytes) + bytes;
  int64_t peak = device->peakBytes.load();
  while (now > peak && !device->peakBytes.compare_exchange_weak(peak, now)) {
  }
  return true;
}

RTCGeometryType curveGeometryType(CurveBasis basis, CurveType type) {
  switch (basis) {
    case CurveBasis::Linear:
      if (type == CurveType::Round) return RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE;
      if (type == CurveType::Flat) return RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE;
      break;  // Embree has no normal-oriented linear curve
    case CurveBasis::Bezier:
      return type == CurveType::Round  ? RTC_GEOMETRY_TYPE_ROUND_BEZIER_CURVE
             : type == CurveType::Flat ? RTC_GEOMETRY_TYPE_FLAT_BEZIER_CURVE
                                       : RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_BEZIER_CURVE;
    case CurveBasis::BSpline:
      return type == CurveType::Round  ? RTC_GEOMETRY_TYPE_ROUND_BSPLINE_CURVE
             : type == CurveType::Flat ? RTC_GEOMETRY_TYPE_FLAT_BSPLINE_CURVE
                                       : RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_BSPLINE_CURVE;
    case CurveBasis::CatmullRom:
      return type == CurveType::Round  ? RTC_GEOMETRY_TYPE_ROUND_CATMULL_ROM_CURVE
             : type == CurveType::Flat ? RTC_GEOMETRY_TYPE_FLAT_CATMULL_ROM_CURVE
                                       : RTC_GEOMETRY_TYPE_NORMAL_ORIENTED_CATMULL_ROM_CURVE;
  }
  throw Error("Embree: normal-oriented curves need a cubic basis (bezier, bspline or catmull_rom)");
}

inline void toRTCRay(const Ray& r, RTCRay& out) {
  out.org_x = r.origin.x; out.org_y = r.origin.y; out.org_z = r.origin.z;
  out.dir_x = r.direction.x; out.dir_y = r.direction.y; out.dir_z = r.direction.z;
  out.tnear = r.tMin;
  out.tfar = r.tMax;
  out.time = 0;
  out.mask = r.mask;
  out.id = 0;
  out.flags = 0;
}

inline Ray fromRTCRay(const RTCRay& r) {
  Ray out;
  out.origin = {r.org_x, r.org_y, r.org_z};
  out.direction = {r.dir_x, r.dir_y, r.dir_z};
  out.tMin = r.tnear;
  out.tMax = r.tfar;
  out.mask = r.mask;
  return out;
}

void userBounds(const RTCBoundsFunctionArguments* args) {
  auto* g = static_cast<const UserGeometry*>(args->geometryUserPtr);
  Vec3f lo, hi;
  g->bounds(args->primID, lo, hi);
  RTCBounds* b = args->bounds_o;
  b->lower_x = lo.x; b->lower_y = lo.y; b->lower_z = lo.z;
  b->upper_x = hi.x; b->upper_y = hi.y; b->upper_z = hi.z;
}

// User geometry is called with N = 1 from rtcIntersect1 and with N = 16 from packets
// (intersectPacket); valid[k] marks the rays this primitive's bounds were hit by. The ray and
// hit fields of lane k are read and written through Embree's RTCRayN/RTCHitN accessors,
// whose layout for N = 1 is that of RTCRayHit.
Ray rayOfLane(RTCRayN* ray, unsigned N, unsigned k) {
  Ray out;
  out.origin = {RTCRayN_org_x(ray, N, k), RTCRayN_org_y(ray, N, k), RTCRayN_org_z(ray, N, k)};
  out.direction = {RTCRayN_dir_x(ray, N, k), RTCRayN_dir_y(ray, N, k), RTCRayN_dir_z(ray, N, k)};
  out.tMin = RTCRayN_tnear(ray, N, k);
  out.tMax = RTCRayN_tfar(ray, N, k);
  out.mask = RTCRayN_mask(ray, N, k);
  return out;
}

void userIntersect(const RTCIntersectFunctionNArguments* args) {
  auto* g = static_cast<const UserGeometry*>(args->geometryUserPtr);
  const unsigned N = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, N);
  RTCHitN* hitN = RTCRayHitN_HitN(args->rayhit, N);
  for (unsigned k = 0; k < N; ++k) {
    if (!args->valid[k]) continue;
    RayHit hit;
    hit.t = RTCRayN_tfar(ray, N, k);
    if (!g->intersect(args->primID, rayOfLane(ray, N, k), hit)) continue;
    RTCRayN_tfar(ray, N, k) = hit.t;
    RTCHitN_u(hitN, N, k) = hit.u;
    RTCHitN_v(hitN, N, k) = hit.v;
    RTCHitN_Ng_x(hitN, N, k) = hit.ng.x;
    RTCHitN_Ng_y(hitN, N, k) = hit.ng.y;
    RTCHitN_Ng_z(hitN, N, k) = hit.ng.z;
    RTCHitN_primID(hitN, N, k) = args->primID;
    RTCHitN_geomID(hitN, N, k) = args->geomID;
    RTCHitN_instID(hitN, N, k, 0) = args->context->instID[0];
  }
}

void userOccluded(const RTCOccludedFunctionNArguments* args) {
  auto* g = static_cast<const UserGeometry*>(args->geometryUserPtr);
  const unsigned N = args->N;
  for (unsigned k = 0; k < N; ++k) {
    if (!args->valid[k]) continue;
    if (g->occluded(args->primID, rayOfLane(args->ray, N, k)))
      RTCRayN_tfar(args->ray, N, k) = -std::numeric_limits<float>::infinity();
  }
}

}  // namespace

bool UserGeometry::occluded(uint32_t primId, const Ray& ray) const {
  RayHit hit;
  hit.t = ray.tMax;
  return intersect(primId, ray, hit);
}

EmbreeScene::EmbreeScene(bool robust) : robust_(robust) {
  device_ = std::make_shared<Device>();
  device_->handle = rtcNewDevice(nullptr);
  if (!device_->handle) throw Error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(device_->handle, recordEmbreeError, &device_->lastError);
  rtcSetDeviceMemoryMonitorFunction(device_->handle, countEmbreeMemory<Device>, device_.get());
  scene_ = rtcNewScene(device_->handle);
  rtcSetSceneFlags(scene_, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
}

EmbreeScene::EmbreeScene(std::shared_ptr<Device> device, bool robust)
    : device_(std::move(device)), robust_(robust), isPrototype_(true) {
  scene_ = rtcNewScene(device_->handle);
  rtcSetSceneFlags(scene_, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
}

RTCDevice EmbreeScene::device() const {
  return device_->handle;
}

int64_t EmbreeScene::memoryBytes() const {
  return device_->bytes.load();
}
int64_t EmbreeScene::peakMemoryBytes() const {
  return device_->peakBytes.load();
}

uint32_t EmbreeScene::addTriangles(const std::vector<Vec3f>& positions,
                                   const std::vector<uint32_t>& indices, uint32_t mask) {
  RTCGeometry geom = rtcNewGeometry(device_->handle, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree reads vertex buffers with 16-byte loads: one float of padding at the end.
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                        positions.size() + 1));
  std::memcpy(v, positions.data(), positions.size() * sizeof(Vec3f));
  auto* i = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                           RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                           indices.size() / 3));
  std::memcpy(i, indices.data(), indices.size() * sizeof(uint32_t));
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  return id;
}

uint32_t EmbreeScene::addUserGeometry(const UserGeometry* geometry, uint32_t primitiveCount,
                                      uint32_t mask) {
  RTCGeometry geom = rtcNewGeometry(device_->handle, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, primitiveCount);
  rtcSetGeometryUserData(geom, const_cast<UserGeometry*>(geometry));
  rtcSetGeometryBoundsFunction(geom, userBounds, nullptr);
  rtcSetGeometryIntersectFunction(geom, userIntersect);
  rtcSetGeometryOccludedFunction(geom, userOccluded);
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  return id;
}

namespace {

// Round curves are one-sided: Embree reports the inside of a tube too, where a ray that
// left a strand (a shadow ray towards a light behind it, a path through it) would meet its
// own back wall and scatter a second time. A fibre's scattering function covers the whole
// cross-section at the entry point, so hits from inside (the ray along Embree's outward
// normal) are dropped, for closest hits and occlusion alike.
void rejectHitsFromInside(const RTCFilterFunctionNArguments* args) {
  for (unsigned k = 0; k < args->N; ++k) {
    if (args->valid[k] != -1) continue;
    float d = RTCRayN_dir_x(args->ray, args->N, k) * RTCHitN_Ng_x(args->hit, args->N, k) +
              RTCRayN_dir_y(args->ray, args->N, k) * RTCHitN_Ng_y(args->hit, args->N, k) +
              RTCRayN_dir_z(args->ray, args->N, k) * RTCHitN_Ng_z(args->hit, args->N, k);
    if (d > 0) args->valid[k] = 0;
  }
}

}  // namespace

uint32_t EmbreeScene::addCurves(CurveBasis basis, CurveType type,
                                const std::vector<CurveVertex>& controlPoints,
                                const std::vector<uint32_t>& segmentStarts, const std::vector<Vec3f>* normals,
                                uint32_t mask) {
  RTCGeometryType geometryType = curveGeometryType(basis, type);
  bool oriented = type == CurveType::NormalOriented;
  if (oriented != (normals != nullptr))
    throw Error(oriented ? "Embree: normal-oriented curves need one normal per control point"
                         : "Embree: only normal-oriented curves take normals");
  if (oriented && normals->size() != controlPoints.size())
    throw Error("Embree: normal-oriented curves need one normal per control point (" +
                std::to_string(controlPoints.size()) + "), got " + std::to_string(normals->size()));
  uint32_t span = basis == CurveBasis::Linear ? 2 : 4;
  for (uint32_t start : segmentStarts)
    if (uint64_t(start) + span > controlPoints.size())
      throw Error("Embree: a curve segment starting at control point " + std::to_string(start) + " needs " +
                  std::to_string(span) + " points; there are " + std::to_string(controlPoints.size()));
  RTCGeometry geom = rtcNewGeometry(device_->handle, geometryType);
  auto* v = static_cast<CurveVertex*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, sizeof(CurveVertex), controlPoints.size()));
  std::memcpy(v, controlPoints.data(), controlPoints.size() * sizeof(CurveVertex));
  auto* i = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT,
                                                           sizeof(uint32_t), segmentStarts.size()));
  std::memcpy(i, segmentStarts.data(), segmentStarts.size() * sizeof(uint32_t));
  if (oriented) {
    // As vertex buffers, read with 16-byte loads: one float of padding at the end.
    auto* n = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_NORMAL, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), normals->size() + 1));
    std::memcpy(n, normals->data(), normals->size() * sizeof(Vec3f));
  }
  if (type == CurveType::Round) {
    rtcSetGeometryIntersectFilterFunction(geom, rejectHitsFromInside);
    rtcSetGeometryOccludedFilterFunction(geom, rejectHitsFromInside);
  }
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  return id;
}

std::unique_ptr<EmbreeScene> EmbreeScene::newPrototype() const {
  if (isPrototype_) throw Error("Embree: instances are single-level (a prototype cannot hold instances)");
  return std::unique_ptr<EmbreeScene>(new EmbreeScene(device_, robust_));
}

uint32_t EmbreeScene::addInstance(const EmbreeScene& prototype, const Transform& toWorld, uint32_t mask) {
  if (isPrototype_) throw Error("Embree: instances are single-level (a prototype cannot hold instances)");
  if (prototype.device_ != device_)
    throw Error("internal: an instance of a prototype from another Embree device");
  if (!prototype.committed_) throw Error("internal: a prototype must be committed before it is instanced");
  RTCGeometry geom = rtcNewGeometry(device_->handle, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(geom, prototype.scene_);
  const std::array<double, 16>& m = toWorld.matrix();
  float rows[12];
  for (int k = 0; k < 12; ++k) rows[k] = float(m[k]);
  rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, rows);
  rtcSetGeometryMask(geom, mask);
  rtcCommitGeometry(geom);
  uint32_t id = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  return id;
}

void EmbreeScene::commit() {
  rtcCommitScene(scene_);
  committed_ = true;
  if (!device_->lastError.empty()) throw Error("Embree: " + device_->lastError);
}

void EmbreeScene::bounds(Vec3f& lower, Vec3f& upper) const {
  RTCBounds b;
  rtcGetSceneBounds(scene_, &b);
  lower = Vec3f(b.lower_x, b.lower_y, b.lower_z);
  upper = Vec3f(b.upper_x, b.upper_y, b.upper_z);
}

void EmbreeScene::interpolateCurve(uint32_t geomId, uint32_t primId, float u, float value[4],
                                   float derivative[4]) const {
  RTCGeometry geom = rtcGetGeometry(scene_, geomId);
  rtcInterpolate1(geom, primId, u, 0.0f, RTC_BUFFER_TYPE_VERTEX, 0, value, derivative, nullptr, 4);
}

bool EmbreeScene::intersect(const Ray& ray, RayHit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  toRTCRay(ray, rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.geomId = rh.hit.geomID;
  hit.primId = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  hit.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  hit.instId = rh.hit.instID[0];
  return true;
}

void EmbreeScene::intersectPacket(const Ray* rays, int count, RayHit* hits, bool* found) const {
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[16];
  for (int k = 0; k < 16; ++k) {
    valid[k] = k < count && isValidRay(rays[k]) ? -1 : 0;
    if (!valid[k]) continue;
    const Ray& r = rays[k];
    packet.ray.org_x[k] = r.origin.x, packet.ray.org_y[k] = r.origin.y, packet.ray.org_z[k] = r.origin.z;
    packet.ray.dir_x[k] = r.direction.x, packet.ray.dir_y[k] = r.direction.y, packet.ray.dir_z[k] = r.direction.z;
    packet.ray.tnear[k] = r.tMin;
    packet.ray.tfar[k] = r.tMax;
    packet.ray.time[k] = 0;
    packet.ray.mask[k] = r.mask;
    packet.ray.id[k] = 0;
    packet.ray.flags[k] = 0;
    packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    packet.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scene_, &context, &packet);
  for (int k = 0; k < count; ++k) {
    found[k] = valid[k] && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    if (!found[k]) continue;
    RayHit& hit = hits[k];
    hit.t = packet.ray.tfar[k];
    hit.geomId = packet.hit.geomID[k];
    hit.primId = packet.hit.primID[k];
    hit.u = packet.hit.u[k];
    hit.v = packet.hit.v[k];
    hit.ng = {packet.hit.Ng_x[k], packet.hit.Ng_y[k], packet.hit.Ng_z[k]};
    hit.instId = packet.hit.instID[0][k];
  }
}

bool EmbreeScene::occluded(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r;
  toRTCRay(ray, r);
  rtcOccluded1(scene_, &context, &r);
  return r.tfar < 0;
}

}  // namespace lancer
