#include "plugins/lsystem/plant_shape.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/geometry/curves.h"
#include "core/math/float_error.h"

namespace lancer::lsystem {

struct PlantShape::Piece {
  const PlantPiece* data = nullptr;
  std::unique_ptr<EmbreeScene> scene;
  uint32_t branchGeometry = ~0u, leafGeometry = ~0u;
  Vec3f lower, upper;
  std::vector<double> areaCdf;  // branches, then leaves
  double area = 0;
};

namespace {

float indexBits(uint32_t index) {
  float f;
  std::memcpy(&f, &index, sizeof f);
  return f;
}
uint32_t bitsIndex(float f) {
  uint32_t index;
  std::memcpy(&index, &f, sizeof index);
  return index;
}

// The lateral area of a cone frustum: pi (r0 + r1) times its slant height.
double coneArea(const CurveVertex& a, const CurveVertex& b) {
  double h = length(Vec3d(b.p) - Vec3d(a.p)), dr = double(b.radius) - double(a.radius);
  return M_PI * (double(a.radius) + double(b.radius)) * std::sqrt(h * h + dr * dr);
}

double triangleArea(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  return 0.5 * length(cross(Vec3d(b) - Vec3d(a), Vec3d(c) - Vec3d(a)));
}

size_t pickFromCdf(const std::vector<double>& cdf, double u) {
  size_t i = size_t(std::upper_bound(cdf.begin(), cdf.end(), u * cdf.back()) - cdf.begin());
  return std::min(i, cdf.size() - 1);
}

}  // namespace

PlantShape::PlantShape(PlantGeometry plant, const Transform& toWorld, std::vector<Color> colors,
                       std::string description)
    : plant_(std::move(plant)), colors_(std::move(colors)), description_(std::move(description)) {
  for (const PlantPiece& data : plant_.pieces) {
    auto piece = std::make_unique<Piece>();
    piece->data = &data;
    double sum = 0;
    for (size_t k = 0; k < data.branchCount(); ++k)
      piece->areaCdf.push_back(sum += coneArea(data.branchPoints[2 * k], data.branchPoints[2 * k + 1]));
    for (size_t k = 0; k < data.leafCount(); ++k) {
      const uint32_t* t = &data.leafIndices[3 * k];
      piece->areaCdf.push_back(
          sum += triangleArea(data.leafPositions[t[0]], data.leafPositions[t[1]], data.leafPositions[t[2]]));
    }
    piece->area = sum;
    pieces_.push_back(std::move(piece));
  }
  uint64_t first = 0;
  for (const PlantPart& p : plant_.parts) {
    Transform xf = toWorld * p.toPlant;
    const Piece& piece = *pieces_[p.piece];
    InstanceTransform placement(xf);
    double area = piece.area * placement.areaScale();
    parts_.push_back({p.piece, std::move(placement), xf.isIdentity(),
                      p.toPlant.isIdentity() ? nullptr : &p.toPlant, p.colorOffset, uint32_t(first), area});
    first += piece.data->branchCount() + piece.data->leafCount();
    if (first > 0xffffffffull) throw Error("the plant has more than 2^32 primitives once flattened");
    partAreaCdf_.push_back(totalArea_ += area);
  }
  buildPieces();
}

PlantShape::~PlantShape() = default;

uint32_t PlantShape::attach(EmbreeScene& scene, uint32_t mask) {
  return scene.addUserGeometry(this, uint32_t(parts_.size()), mask);
}

void PlantShape::buildPieces() {
  auto start = std::chrono::steady_clock::now();
  for (auto& piece : pieces_) {
    const PlantPiece& d = *piece->data;
    // One Embree device for the plant: the first piece's scene, then scenes on its device.
    piece->scene =
        piece.get() == pieces_[0].get() ? std::make_unique<EmbreeScene>() : pieces_[0]->scene->newPrototype();
    if (d.branchCount()) {
      std::vector<uint32_t> starts(d.branchCount());
      for (size_t k = 0; k < starts.size(); ++k) starts[k] = uint32_t(2 * k);
      piece->branchGeometry =
          piece->scene->addCurves(CurveBasis::Linear, CurveType::Round, d.branchPoints, starts, nullptr, ~0u);
    }
    if (d.leafCount()) piece->leafGeometry = piece->scene->addTriangles(d.leafPositions, d.leafIndices, ~0u);
    piece->scene->commit();
    piece->scene->bounds(piece->lower, piece->upper);
  }
  buildSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int64_t PlantShape::memoryBytes() const {
  return pieces_.empty() || !pieces_[0]->scene ? 0 : pieces_[0]->scene->memoryBytes();
}

void PlantShape::bounds(uint32_t index, Vec3f& lower, Vec3f& upper) const {
  const Part& part = parts_[index];
  const Piece& piece = *pieces_[part.piece];
  Vec3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  if (piece.lower.x > piece.upper.x) {  // an empty piece: a point Embree never hits
    lower = upper = Vec3f(part.xf.toWorld.point(Vec3d(0, 0, 0)));
    return;
  }
  for (int c = 0; c < 8; ++c) {
    Vec3d corner(c & 1 ? piece.upper.x : piece.lower.x, c & 2 ? piece.upper.y : piece.lower.y,
                 c & 4 ? piece.upper.z : piece.lower.z);
    Vec3d w = part.xf.toWorld.point(corner);
    lo = min(lo, w), hi = max(hi, w);
  }
  // Rounding to float, and the float traversal of the piece: a relative pad.
  Vec3d pad = (abs(lo) + abs(hi)) * 1e-6 + (hi - lo) * 1e-6;
  lower = Vec3f(lo - pad);
  upper = Vec3f(hi + pad);
}

Ray PlantShape::toPiece(const Part& part, const Ray& ray) const {
  return part.identity ? ray : part.xf.rayToObject(ray);
}

bool PlantShape::intersect(uint32_t index, const Ray& ray, RayHit& hit) const {
  const Part& part = parts_[index];
  const Piece& piece = *pieces_[part.piece];
  Ray local = toPiece(part, ray);
  local.tMax = std::min(ray.tMax, hit.t);
  RayHit inner;
  if (!piece.scene->intersect(local, inner) || !(inner.t < hit.t)) return false;
  uint32_t primitive = inner.geomId == piece.branchGeometry
                           ? inner.primId
                           : uint32_t(piece.data->branchCount()) + inner.primId;
  hit.t = inner.t;
  hit.u = inner.u;
  hit.v = inner.v;
  hit.ng = {indexBits(primitive), 0, 0};
  return true;
}

bool PlantShape::occluded(uint32_t index, const Ray& ray) const {
  const Part& part = parts_[index];
  return pieces_[part.piece]->scene->occluded(toPiece(part, ray));
}

SurfaceHit PlantShape::pieceHit(const Piece& piece, uint32_t index, const Ray& ray, const RayHit& hit) const {
  const PlantPiece& d = *piece.data;
  if (index < d.branchCount()) {
    const CurveVertex* cone = &d.branchPoints[2 * size_t(index)];
    // The normal of the sphere-swept cone at p: p minus the centre of the sphere that
    // touches there, c(s) with s = (D.(p - P0) + r0 dr) / (D.D - dr^2), clamped to the
    // segment (its end caps). curveSurfaceHit normalises it and turns it outwards.
    Vec3d p = Vec3d(ray.origin) + Vec3d(ray.direction) * double(hit.t);
    Vec3d p0(cone[0].p), axis = Vec3d(cone[1].p) - p0;
    double dr = double(cone[1].radius) - double(cone[0].radius);
    double denominator = dot(axis, axis) - dr * dr;
    double s = denominator > 0 ? (dot(axis, p - p0) + double(cone[0].radius) * dr) / denominator : 0.5;
    s = std::clamp(s, 0.0, 1.0);
    RayHit curveHit = hit;
    curveHit.primId = index;
    curveHit.ng = Vec3f(p - (p0 + axis * s));
    return curveSurfaceHit(CurveBasis::Linear, CurveType::Round, cone, ray, curveHit);
  }
  uint32_t k = index - uint32_t(d.branchCount());
  const uint32_t* t = &d.leafIndices[3 * size_t(k)];
  const Vec3f &a = d.leafPositions[t[0]], &b = d.leafPositions[t[1]], &c = d.leafPositions[t[2]];
  float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  SurfaceHit s;
  Vec3f wa = a * b0, wb = b * b1, wc = c * b2;
  s.p = wa + wb + wc;
  s.pError = (abs(wa) + abs(wb) + abs(wc)) * gamma(7);  // pbrt-v4's bound for barycentric points
  s.dpdu = b - a;
  s.dpdv = c - a;
  Vec3f n = cross(s.dpdu, s.dpdv);
  float len = length(n);
  s.ng = s.ns = len > 0 ? n / len : Vec3f(0, 0, 1);
  s.uv = {b1, b2};
  s.objectP = s.p;
  s.barycentric = {b1, b2};
  return s;
}

SurfaceHit PlantShape::surfaceHit(const Ray& ray, const RayHit& hit) const {
  const Part& part = parts_[hit.primId];
  const Piece& piece = *pieces_[part.piece];
  uint32_t index = bitsIndex(hit.ng.x);
  SurfaceHit s = pieceHit(piece, index, toPiece(part, ray), hit);
  // objectP is the plant's own (solid textures): the same point flat or placed.
  if (part.toPlant) s.objectP = part.toPlant->point(s.objectP);
  if (!part.identity) part.xf.hitToWorld(s);
  s.primId = part.firstPrimitive + index;
  return s;
}

SurfaceSample PlantShape::sampleArea(Vec2f u, float uPick) const {
  if (!(totalArea_ > 0)) throw Error("internal: sampling a plant without area");
  // A part by area, then a primitive of its piece by area; uPick is reused after each pick.
  size_t p = pickFromCdf(partAreaCdf_, uPick);
  double lo = p ? partAreaCdf_[p - 1] : 0, width = partAreaCdf_[p] - lo;
  double v = width > 0 ? std::clamp((double(uPick) * totalArea_ - lo) / width, 0.0, 0.999999) : 0.5;
  const Part& part = parts_[p];
  const Piece& piece = *pieces_[part.piece];
  const PlantPiece& d = *piece.data;
  size_t k = pickFromCdf(piece.areaCdf, v);
  SurfaceSample out;
  if (k < d.branchCount()) {
    // On the cone's side: along it with density in proportion to the radius, around it
    // uniformly.
    const CurveVertex &a = d.branchPoints[2 * k], &b = d.branchPoints[2 * k + 1];
    double r0 = a.radius, r1 = b.radius, dr = r1 - r0;
    double target = double(u.x) * (r0 + 0.5 * dr);
    // s solves r0 s + dr s^2 / 2 = target, in the form that needs no division by dr.
    double root = r0 + std::sqrt(std::max(0.0, r0 * r0 + 2 * dr * target));
    double s = root > 0 ? std::clamp(2 * target / root, 0.0, 1.0) : double(u.x);
    Vec3d p0(a.p), axis = Vec3d(b.p) - p0;
    double h = length(axis);
    Vec3d w = h > 0 ? axis / h : Vec3d(0, 1, 0);
    Vec3d x = std::abs(w.x) < 0.9 ? normalize(cross(w, Vec3d(1, 0, 0))) : normalize(cross(w, Vec3d(0, 1, 0)));
    Vec3d y = cross(w, x);
    double phi = 2 * M_PI * double(u.y);
    Vec3d radial = x * std::cos(phi) + y * std::sin(phi);
    double r = r0 + s * dr;
    out.p = Vec3f(p0 + axis * s + radial * r);
    out.n = Vec3f(normalize(radial * h - w * dr));
    out.pError = abs(out.p) * gamma(8);
  } else {
    const uint32_t* t = &d.leafIndices[3 * (k - d.branchCount())];
    float su = std::sqrt(u.x), b0 = 1 - su, b1 = u.y * su;
    const Vec3f &a = d.leafPositions[t[0]], &b = d.leafPositions[t[1]], &c = d.leafPositions[t[2]];
    out.p = a * b0 + b * b1 + c * (1 - b0 - b1);
    out.n = normalize(cross(b - a, c - a));
    out.pError = (abs(a) + abs(b) + abs(c)) * gamma(7);
  }
  if (!part.identity) part.xf.sampleToWorld(out);
  return out;
}

bool PlantShape::attribute(const std::string& name, uint32_t primId, Vec2f, Color& value) const {
  if (name != "color" || colors_.empty()) return false;
  // The part holding the flattened primitive, then its piece's colour index.
  auto next = std::upper_bound(parts_.begin(), parts_.end(), primId,
                               [](uint32_t id, const Part& p) { return id < p.firstPrimitive; });
  if (next == parts_.begin()) return false;
  const Part& part = *(next - 1);
  const PlantPiece& d = *pieces_[part.piece]->data;
  uint32_t index = primId - part.firstPrimitive;
  uint32_t color = index < d.branchCount() ? d.branchColor[index] : d.leafColor[index - d.branchCount()];
  value = colors_[std::min<size_t>(size_t(color) + part.colorOffset, colors_.size() - 1)];
  return true;
}

std::string PlantShape::describe() const {
  std::string out = description_ + ": " + std::to_string(plant_.flattenedBranches()) + " branches, " +
                    std::to_string(plant_.flattenedLeaves()) + " leaf triangles";
  if (plant_.parts.size() > 1)
    out += " (stored once: " + std::to_string(plant_.storedBranches()) + " branches, " +
           std::to_string(plant_.storedLeaves()) + " leaf triangles, in " +
           std::to_string(plant_.pieces.size()) + " pieces placed by " + std::to_string(plant_.parts.size()) +
           " parts)";
  return out;
}

}  // namespace lancer::lsystem
