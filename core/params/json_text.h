// Scene JSON as it enters lancer: parsed from text, or handed over whole (Python dicts,
// --set values), and checked once, before any part reads it, for what would otherwise
// fail deep inside (or crash) far from its cause:
//   - nesting deeper than kMaxJsonDepth: the JSON library's serialiser, the loader and
//     every reader walk values recursively, so a 100,000-deep file would overflow the
//     stack; scenes nest a few levels (a CSG tree a few dozen);
//   - duplicate keys, which the JSON library resolves silently (the last one wins);
//   - numbers that are not finite or do not fit a float (|x| > 3.4e38): the renderer
//     computes in float, where such a value is Inf, and an Inf radius or angle blackens
//     a render (every sample non-finite) instead of failing with its path.
// Errors are one line: "NAME:LINE: ..." for text (syntax, depth, duplicate keys, numbers),
// "NAME: JSON.PATH: ..." for JSON handed over whole.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

namespace lancer {

constexpr int kMaxJsonDepth = 512;

// Parses JSON text with the checks above; the result holds only finite float-range numbers.
// Messages name the line ("NAME:LINE: ..."), or not, for text that is one serialised
// value (a Python dict) whose user never saw its lines ("NAME: objects[0].radius: ...").
enum class JsonLines { Named, Unnamed };
nlohmann::ordered_json parseJsonText(const std::string& text, const std::string& name,
                                     JsonLines lines = JsonLines::Named);

// The same checks on JSON that did not come from parseJsonText (no line, so the JSON
// path is named), but for NaN and Inf, which every reader refuses with what its key
// expects. Iterative: it must not itself overflow on the depth it refuses.
void checkJsonValues(const nlohmann::ordered_json& json, const std::string& name);

// "1e+39 is beyond the range of a float (|x| <= 3.4e38)" when |value| does not fit a
// float, "" otherwise (value finite). The loader's number readers share the wording.
std::string floatRangeProblem(double value);

}  // namespace lancer
