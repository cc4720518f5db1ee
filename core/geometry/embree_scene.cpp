#include "core/geometry/embree_scene.h"

#include <cstring>
#include <string>

#include "core/error.h"

namespace lancer {

namespace {

// Embree calls this from inside its C code, where no exception may pass: keep the
// message, and commit() turns it into an Error.
void recordEmbreeError(void* userPtr, RTCError code, const char* message) {
  if (code == RTC_ERROR_NONE) return;
  auto* last = static_cast<std::string*>(userPtr);
  if (last->empty()) *last = message ? message : "unknown error";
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

void userIntersect(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  auto* g = static_cast<const UserGeometry*>(args->geometryUserPtr);
  RTCRayHit* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1: rtcIntersect1 only
  Ray ray = fromRTCRay(rh->ray);
  RayHit hit;
  hit.t = rh->ray.tfar;
  if (!g->intersect(args->primID, ray, hit)) return;
  rh->ray.tfar = hit.t;
  rh->hit.u = hit.u;
  rh->hit.v = hit.v;
  rh->hit.Ng_x = hit.ng.x; rh->hit.Ng_y = hit.ng.y; rh->hit.Ng_z = hit.ng.z;
  rh->hit.primID = args->primID;
  rh->hit.geomID = args->geomID;
  rh->hit.instID[0] = args->context->instID[0];
}

void userOccluded(const RTCOccludedFunctionNArguments* args) {
  if (!args->valid[0]) return;
  auto* g = static_cast<const UserGeometry*>(args->geometryUserPtr);
  RTCRay* r = reinterpret_cast<RTCRay*>(args->ray);
  if (g->occluded(args->primID, fromRTCRay(*r))) r->tfar = -std::numeric_limits<float>::infinity();
}

}  // namespace

bool UserGeometry::occluded(uint32_t primId, const Ray& ray) const {
  RayHit hit;
  hit.t = ray.tMax;
  return intersect(primId, ray, hit);
}

EmbreeScene::EmbreeScene(bool robust) : robust_(robust) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw Error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(device_, recordEmbreeError, &lastError_);
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

uint32_t EmbreeScene::addTriangles(const std::vector<Vec3f>& positions,
                                   const std::vector<uint32_t>& indices, uint32_t mask) {
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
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
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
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

void EmbreeScene::commit() {
  rtcCommitScene(scene_);
  if (!lastError_.empty()) throw Error("Embree: " + lastError_);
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
  return true;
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
