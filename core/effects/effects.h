// Effects on demand: an effect is a named piece of work a render may do ("refraction",
// "media", "shadow_rays lights[0] (point)"). The parts of a scene declare the effects
// they need and why; the integrator (and the core functions every integrator shares)
// declare which effects they carry out. The analysis (core/analysis/) asks every part,
// then an effect runs when something requests it, something handles it and nothing
// blocks it. The core names no part: a plugin material, medium, pass or integrator
// declares its own effects, by name, and the report lists them with the others.
//
//   b.declare("refraction", "no material in use has kt > 0");     // the entry, and why not
//   b.request("refraction", "kt > 0 in", "'glass'");               // a material needs it
//   b.handle("refraction");                                        // the integrator traces it
//   b.block("refraction", "max_depth 1 leaves no segment ...");    // ... but not here
//
// Integrators test the result through an EffectId, interned once (a static), so that a
// flag test in the hot loop is an index into a bit vector:
//
//   static const EffectId kRefraction = effectId("refraction");
//   if (scene.effects.runs(kRefraction)) ...
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace lancer {

// A stable small integer for an effect name, the same for every scene of the process.
struct EffectId {
  uint32_t index = ~0u;
};
EffectId effectId(std::string_view name);

// One entry of the report: whether the effect runs, and why.
struct Effect {
  std::string name;
  bool runs = false;
  std::string why;
};

// The analysis's result: read by integrators and the report.
class Effects {
 public:
  bool runs(EffectId id) const {
    return id.index < 64 ? (low_ >> id.index) & 1 : id.index - 64 < high_.size() && high_[id.index - 64];
  }
  bool runs(std::string_view name) const { return runs(effectId(name)); }
  // Every declared effect, in declaration order.
  const std::vector<Effect>& list() const { return list_; }
  const Effect* find(std::string_view name) const;
  // Turns an effect on or off after the analysis (tests that probe one code path).
  void set(std::string_view name, bool runs);

 private:
  friend class EffectsBuilder;
  void setFlag(EffectId id, bool runs);
  uint64_t low_ = 0;         // ids below 64 (the core's among them): one bit each
  std::vector<bool> high_;   // ids from 64 on, by index - 64
  std::vector<Effect> list_;
};

// Gathers the declarations of every part of a scene; finish() decides.
class EffectsBuilder {
 public:
  // The effect's report entry (declaration order is report order) and its reason when
  // nothing requests it. Declaring twice keeps the first reason.
  void declare(std::string_view name, std::string absentWhy);
  // A part needs the effect. Requests with the same reason are merged into one phrase:
  // reason "kt > 0 in" with subjects 'a' and 'b' reads "kt > 0 in 'a', 'b'"; a reason
  // with "{}" takes the subjects there ("textures {} filter over the pixel footprint").
  // Different reasons are joined by "; ". Declares the effect if it is not yet.
  void request(std::string_view name, const std::string& reason, const std::string& subject = "");
  // The integrator (or a core function that every integrator calls) carries it out.
  void handle(std::string_view name);
  // It cannot run in this render, whatever requests it; why replaces the reason.
  void block(std::string_view name, std::string why);
  // An effect decided outright by the part that owns it (a light's shadow rays).
  void decide(std::string_view name, bool runs, std::string why);

  bool requested(std::string_view name) const;
  bool handled(std::string_view name) const;
  // Whether the effect will run, as finish() would decide it now.
  bool runs(std::string_view name) const;

  // Requested effects that nothing handles do not run; their entry says so, naming
  // `handlerLabel` (e.g. "the 'path' integrator").
  Effects finish(const std::string& handlerLabel) const;

 private:
  struct Reason {
    std::string text;
    std::vector<std::string> subjects;
  };
  struct Entry {
    std::string name;
    std::string absentWhy;
    std::vector<Reason> reasons;
    bool requested = false, handled = false, blocked = false;
    bool decided = false, decidedRuns = false;
    std::string blockWhy;
  };
  Entry& entry(std::string_view name);
  const Entry* lookup(std::string_view name) const;
  static bool entryRuns(const Entry& e);
  static std::string reasonText(const Entry& e);

  std::vector<Entry> entries_;
  std::map<std::string, size_t, std::less<>> index_;
};

// "'a', 'b', 'c', 'd', and 3 more": a set of names for a reason.
std::string quotedList(const std::vector<std::string>& names, size_t limit = 4);

}  // namespace lancer
