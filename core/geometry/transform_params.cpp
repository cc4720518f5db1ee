// The "transform" key of objects: a list of steps applied in order.
#include "core/error.h"
#include "core/geometry/shape.h"
#include "core/params/params.h"

namespace lancer {


Transform readTransform(const Params& params, const std::string& key) {
  Transform total;
  if (!params.has(key)) return total;
  if (!params.raw(key).is_array()) params.fail(key, "expected a list of transform steps, got " + describeJson(params.raw(key)));
  for (const Params& step : params.objects(key)) {
    std::vector<std::string> keys = step.keys();
    if (keys.size() != 1) {
      std::string got;
      for (const std::string& k : keys) got += (got.empty() ? "" : ", ") + ("'" + k + "'");
      step.fail("", "expected one of {\"scale\"}, {\"rotate\"}, {\"translate\"}, {\"matrix\"} per step, got " +
                        (keys.empty() ? std::string("an empty step") : "the keys " + got));
    }
    const std::string& kind = keys[0];
    Transform t;
    if (kind == "scale") {
      const Json& v = step.raw("scale");
      if (v.is_number()) {
        double s = step.number("scale");
        if (s == 0) step.fail("scale", "expected a non-zero scale, got " + describeJson(v));
        t = Transform::scale({s, s, s});
      } else {
        Vec3d s = step.vec3d("scale");
        if (s.x == 0 || s.y == 0 || s.z == 0) step.fail("scale", "expected a non-zero scale, got " + describeJson(v));
        t = Transform::scale(s);
      }
    } else if (kind == "rotate") {
      std::vector<double> r = step.numbers("rotate");
      if (r.size() != 4) step.fail("rotate", "expected [axis_x, axis_y, axis_z, degrees]");
      Vec3d axis{r[0], r[1], r[2]};
      if (lengthSquared(axis) == 0) step.fail("rotate", "the rotation axis is zero");
      t = Transform::rotate(axis, r[3]);
    } else if (kind == "translate") {
      t = Transform::translate(step.vec3d("translate"));
    } else if (kind == "matrix") {
      std::vector<double> m = step.numbers("matrix");
      if (m.size() != 16) step.fail("matrix", "expected 16 numbers (row-major 4x4)");
      if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
        step.fail("matrix", "the last row must be 0, 0, 0, 1");
      std::array<double, 16> a;
      std::copy(m.begin(), m.end(), a.begin());
      t = Transform(a);
      if (t.determinant() == 0) step.fail("matrix", "the matrix is singular");
    } else {
      step.fail(kind, "unknown transform step (expected scale, rotate, translate or matrix)");
    }
    total = t * total;
  }
  return total;
}

}  // namespace lancer
