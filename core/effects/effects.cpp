#include "core/effects/effects.h"

#include <mutex>

#include "core/effects/core_effects.h"

namespace lancer {

EffectId effectId(std::string_view name) {
  static std::mutex mutex;
  static std::map<std::string, uint32_t, std::less<>> ids = [] {
    std::map<std::string, uint32_t, std::less<>> core;  // the fixed ids of core_effects.h
    for (const char* name : effects::kCoreNames) core.emplace(name, uint32_t(core.size()));
    return core;
  }();
  std::lock_guard<std::mutex> lock(mutex);
  auto it = ids.find(name);
  if (it == ids.end()) it = ids.emplace(std::string(name), uint32_t(ids.size())).first;
  return EffectId{it->second};
}

void Effects::setFlag(EffectId id, bool runs) {
  if (id.index < 64) {
    uint64_t bit = uint64_t(1) << id.index;
    low_ = runs ? low_ | bit : low_ & ~bit;
    return;
  }
  size_t i = id.index - 64;
  if (high_.size() <= i) high_.resize(i + 1, false);
  high_[i] = runs;
}

const Effect* Effects::find(std::string_view name) const {
  for (const Effect& e : list_)
    if (e.name == name) return &e;
  return nullptr;
}

void Effects::set(std::string_view name, bool runs) {
  setFlag(effectId(name), runs);
  for (Effect& e : list_)
    if (e.name == name) e.runs = runs;
}

std::string quotedList(const std::vector<std::string>& names, size_t limit) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i == limit) {
      out += ", and " + std::to_string(names.size() - limit) + " more";
      break;
    }
    out += (i ? ", " : "") + names[i];
  }
  return out;
}

EffectsBuilder::Entry& EffectsBuilder::entry(std::string_view name) {
  auto it = index_.find(name);
  if (it != index_.end()) return entries_[it->second];
  index_.emplace(std::string(name), entries_.size());
  entries_.push_back({});
  entries_.back().name = std::string(name);
  return entries_.back();
}

const EffectsBuilder::Entry* EffectsBuilder::lookup(std::string_view name) const {
  auto it = index_.find(name);
  return it == index_.end() ? nullptr : &entries_[it->second];
}

void EffectsBuilder::declare(std::string_view name, std::string absentWhy) {
  Entry& e = entry(name);
  if (e.absentWhy.empty()) e.absentWhy = std::move(absentWhy);
}

void EffectsBuilder::request(std::string_view name, const std::string& reason, const std::string& subject) {
  Entry& e = entry(name);
  e.requested = true;
  for (Reason& r : e.reasons)
    if (r.text == reason) {
      if (!subject.empty()) r.subjects.push_back(subject);
      return;
    }
  e.reasons.push_back(
      {reason, subject.empty() ? std::vector<std::string>{} : std::vector<std::string>{subject}});
}

void EffectsBuilder::handle(std::string_view name) {
  entry(name).handled = true;
}

void EffectsBuilder::block(std::string_view name, std::string why) {
  Entry& e = entry(name);
  if (e.blocked) return;  // the first reason is the one that matters
  e.blocked = true;
  e.blockWhy = std::move(why);
}

void EffectsBuilder::decide(std::string_view name, bool runs, std::string why) {
  Entry& e = entry(name);
  e.decided = true;
  e.decidedRuns = runs;
  e.absentWhy = std::move(why);
}

bool EffectsBuilder::requested(std::string_view name) const {
  const Entry* e = lookup(name);
  return e && e->requested;
}

bool EffectsBuilder::handled(std::string_view name) const {
  const Entry* e = lookup(name);
  return e && e->handled;
}

bool EffectsBuilder::entryRuns(const Entry& e) {
  if (e.decided) return e.decidedRuns;
  return e.requested && e.handled && !e.blocked;
}

bool EffectsBuilder::runs(std::string_view name) const {
  const Entry* e = lookup(name);
  return e && entryRuns(*e);
}

std::string EffectsBuilder::reasonText(const Entry& e) {
  std::string out;
  for (const Reason& r : e.reasons) {
    std::string phrase = r.text;
    std::string subjects = quotedList(r.subjects);
    auto at = phrase.find("{}");
    if (at != std::string::npos)
      phrase.replace(at, 2, subjects);
    else if (!subjects.empty())
      phrase += " " + subjects;
    out += (out.empty() ? "" : "; ") + phrase;
  }
  return out;
}

Effects EffectsBuilder::finish(const std::string& handlerLabel) const {
  Effects result;
  for (const Entry& e : entries_) {
    Effect effect{e.name, entryRuns(e), ""};
    if (e.decided)
      effect.why = e.absentWhy;
    else if (e.blocked && e.requested)
      effect.why = e.blockWhy;
    else if (!e.requested)
      effect.why = e.absentWhy.empty() ? "nothing in the scene calls for it" : e.absentWhy;
    else if (!e.handled)
      effect.why = reasonText(e) + "; not simulated: " + handlerLabel + " does not handle '" + e.name + "'";
    else
      effect.why = reasonText(e);
    result.setFlag(effectId(e.name), effect.runs);
    result.list_.push_back(std::move(effect));
  }
  return result;
}

}  // namespace lancer
