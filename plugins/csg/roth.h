// Ray classification for CSG (the seed's 3.4.3, after Roth 1982): a ray is cut into the
// parts inside and outside a solid, written as the state at the ray's start and the
// ordered list of boundary events where the state flips (a Roth diagram). The diagrams of
// the two operands of a node are combined by the rules of Figure 3.4-9:
//
//   op             left   right   result            (the figure's intersection table has
//   union          in     in      in                 a misprint: its third row reads
//                  in     out     in                 "ext ext ext"; it is out / in -> out)
//                  out    in      in
//                  out    out     out
//   intersection   in     in      in
//                  in     out     out
//                  out    in      out
//                  out    out     out
//   difference     in     in      out
//                  in     out     in
//                  out    in      out
//                  out    out     out
//
// The combination sweeps the two event lists in t order, re-evaluating the rule after each
// event and keeping the events where the result flips.
//
// Coincident faces. The sweep takes the earliest event, and with it the other operand's
// next event when the two t agree to within a tolerance; both are applied before the rule
// is re-evaluated, so the pair yields at most one event. (Each operand's own list is
// alternating, so one event per operand at a time.) An entering and an exiting face at the
// same t of different operands thus never leave a zero-length interval: A - A is empty,
// A u A and A n A are A (crossing for crossing), a flush cut (B sharing a face of A)
// leaves no skin, and two boxes glued face to face make one solid with no inner wall.
// The tolerance for an event at t on a ray o + t d is
//     tol = 64 eps_double (|t| + max|o_i| / max|d_i|) / max(|cos theta|, 1e-3),
// 64 double ulps of the hit point's magnitude in units of t, widened at grazing incidence
// (theta between the ray and the surface normal), where the same face computed by two
// different shapes differs most. The surviving event is taken from the operand whose
// change alone flips the result (the left one when both or neither do).
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/geometry/solid.h"

namespace lancer::csg {

enum class Op { Union, Intersection, Difference };

inline bool combine(Op op, bool a, bool b) {
  switch (op) {
    case Op::Union: return a || b;
    case Op::Intersection: return a && b;
    default: return a && !b;
  }
}

// A boundary event of a (sub)tree: the leaf crossing that produced it, unchanged (the
// leaf's own t, normal, primId and uv, in the leaf's space), which leaf, whether the
// subtree is inside after it, and whether the leaf's outward normal is reversed for the
// subtree (surfaces of a difference's right operand).
struct Event {
  Crossing c;
  uint32_t leaf = 0;
  bool entering = false;
  bool flipped = false;
  double tol = 0;
};

struct Classification {
  bool inside = false;  // at the ray's start (tMin)
  std::vector<Event> events;
  std::vector<Crossing> scratch;  // a leaf's raw crossings
  void clear() {
    inside = false;
    events.clear();
    scratch.clear();
  }
};

// Combines the diagrams of the left (a) and right (b) operands into out.
inline void combine(Op op, const Classification& a, const Classification& b, Classification& out) {
  out.inside = combine(op, a.inside, b.inside);
  out.events.clear();
  bool sa = a.inside, sb = b.inside, state = out.inside;
  size_t i = 0, j = 0, na = a.events.size(), nb = b.events.size();
  while (i < na || j < nb) {
    // The earliest event, and the other operand's next one if it is within tolerance.
    bool fromA = j >= nb || (i < na && a.events[i].c.t <= b.events[j].c.t);
    const Event& first = fromA ? a.events[i] : b.events[j];
    double t0 = first.c.t, tol0 = first.tol;
    bool a0 = sa, b0 = sb;
    size_t lastA = i, lastB = j;
    auto near = [&](const Event& e) { return e.c.t - t0 <= std::max(tol0, e.tol); };
    if (fromA || (i < na && near(a.events[i]))) sa = a.events[i++].entering;
    if (!fromA || (j < nb && near(b.events[j]))) sb = b.events[j++].entering;
    bool next = combine(op, sa, sb);
    if (next == state) continue;
    bool aChanged = sa != a0, bChanged = sb != b0;
    bool useA = aChanged && (combine(op, sa, b0) == next || !(bChanged && combine(op, a0, sb) == next));
    Event e = useA ? a.events[lastA] : b.events[lastB];
    if (!useA && op == Op::Difference) e.flipped = !e.flipped;
    e.entering = next;
    out.events.push_back(e);
    state = next;
  }
}

// A per-thread stack of classifications, so that classifying a ray allocates nothing once
// warm. Taken and returned in LIFO order (a leaf that is itself a CSG of another plugin may
// re-enter).
class ScratchStack {
 public:
  Classification& take() {
    if (used_ == pool_.size()) pool_.push_back(std::make_unique<Classification>());
    Classification& c = *pool_[used_++];
    c.clear();
    return c;
  }
  void give() { --used_; }
  static ScratchStack& local() {
    thread_local ScratchStack stack;
    return stack;
  }

 private:
  std::vector<std::unique_ptr<Classification>> pool_;
  size_t used_ = 0;
};

struct Scratch {
  Classification& c;
  Scratch() : c(ScratchStack::local().take()) {}
  ~Scratch() { ScratchStack::local().give(); }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
};

}  // namespace lancer::csg
