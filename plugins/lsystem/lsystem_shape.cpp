// "lsystem" and "tree": plants as shapes (docs/lsystem.md is the user documentation).
//
//   {"type": "lsystem", "material": "bark",
//    "axiom": "A", "iterations": 7, "angle": 22.5,
//    "productions": ["A -> [&FL!A]/////'[&FL!A]///////'[&FL!A]", "F -> S/////F", "S -> FL",
//                    "L -> ['''^^{-f+f+f-|-f+f+f}]"],
//    "step": 0.1, "width": 0.03, "colors": [[0.3, 0.2, 0.1], [0.2, 0.5, 0.1]]}
//
// Keys of an OL-system (grammar.h, turtle.h):
//   axiom         the initial word: modules, with constant parameters ("A(1,0.5)")
//   productions   strings "pred[: condition] -> successor", or objects {"rule": ...,
//                 "probability": p} for stochastic systems
//   iterations    derivation steps (default 0: the axiom itself)
//   constants     names usable in every expression: {"r1": 0.9}
//   seed          of the stochastic draws (default 0)
//   max_modules   the longest word allowed (default 20,000,000)
// Keys of a timed system, instead of axiom and productions (timed.h):
//   timed         {"axiom": "(a_r,0)", "productions": ["(a_r,1) -> (a_l,0)(b_r,0)", ...],
//                  "time": 2.75, "time_per_frame": 0, "interpretation": {"a_r": "F(age)"}}
//                 the word at time + frame * time_per_frame; each letter drawn as its
//                 interpretation, a parametric word whose parameters may use `age` (the
//                 letter's), `terminal` (its terminal age; its age when it has none) and
//                 `time`. A one-character letter without interpretation is that turtle
//                 symbol; another letter draws nothing.
// Keys of the turtle:
//   angle (22.5 degrees), step (1), width (0.1, a branch's diameter), width_decay (0.7,
//   for '!'), step_decay (0.9, for '"'), instancing (true), instance_min_primitives (1024:
//   a repeated branch that draws fewer is drawn in place)
//   colors        the colours of the attribute "color" by the turtle's colour index (')
//   transform     any affine transform (the plant is traced in its own space)
//
//   {"type": "tree", "depth": 7, "length": 1, "radius": 0.06, "taper": 0.8, "leaf_size": 0.5,
//    "generator": [{"start": [0, 0, 0], "end": [0, 0.4, 0], "replace": false},
//                  {"start": [0, 0.4, 0], "end": [0.35, 0.9, 0]},
//                  {"start": [0, 0.4, 0], "end": [-0.2, 0.8, 0.3], "roll": 90}]}
//
// Keys of a fractal tree (fractal_tree.h): generator (a list of {start, end, roll,
// replace}), depth (5), length (1), radius (0.05), taper (1), leaf_size (0), instancing,
// instance_min_primitives, max_branches (20,000,000), colors (index 0 branches, 1 leaves), transform.
//
// Each builds a PlantShape (plant_shape.h); its figures go to the report's notes.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/lsystem/fractal_tree.h"
#include "plugins/lsystem/grammar.h"
#include "plugins/lsystem/plant_shape.h"
#include "plugins/lsystem/text.h"
#include "plugins/lsystem/timed.h"
#include "plugins/lsystem/turtle.h"

namespace lancer {
namespace {

using namespace lsystem;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A SyntaxError as one line: the key, the column and the text.
[[noreturn]] void failSyntax(const Params& params, const std::string& key, const std::string& text,
                             const SyntaxError& e) {
  params.fail(key, e.message + " at column " + std::to_string(e.offset + 1) + " of \"" + text + "\"");
}

std::map<std::string, double> readConstants(const Params& params) {
  std::map<std::string, double> constants;
  if (!params.has("constants")) return constants;
  Params table = params.object("constants");
  for (const std::string& name : table.keys()) {
    if (!isName(name))
      table.fail("", quotedToken(name) +
                         "' is not a constant's name: letters, digits and '_', not starting with a digit");
    constants[name] = table.number(name);
  }
  table.finish();
  return constants;
}

std::vector<Color> readColors(const Params& params) {
  std::vector<Color> colors;
  if (!params.has("colors")) return colors;
  const Json& list = params.raw("colors");
  if (!list.is_array() || list.empty()) params.fail("colors", "expected a non-empty list of colours");
  for (size_t i = 0; i < list.size(); ++i) {
    Json wrapper = Json::object({{"c", list[i]}});
    Params one(wrapper, params.file(), params.pathOf("colors") + "[" + std::to_string(i) + "]");
    colors.push_back(one.color("c"));
  }
  return colors;
}

TurtleSettings readTurtle(const Params& params) {
  TurtleSettings t;
  t.angle = params.number("angle", 22.5);
  t.step = params.positive("step", 1.0);
  t.width = params.nonNegative("width", 0.1);
  t.widthDecay = params.nonNegative("width_decay", 0.7);
  t.stepDecay = params.nonNegative("step_decay", 0.9);
  t.instancing = params.boolean("instancing", true);
  t.minPrimitives = size_t(params.integer("instance_min_primitives", 1024, 1));
  return t;
}

// The productions of an OL-system: strings, or {"rule", "probability"}.
std::vector<Production> readProductions(const Params& params,
                                        const std::map<std::string, double>& constants) {
  std::vector<Production> productions;
  if (!params.has("productions")) return productions;
  const Json& list = params.raw("productions");
  if (!list.is_array()) params.fail("productions", "expected a list of productions");
  for (size_t i = 0; i < list.size(); ++i) {
    std::string key = "productions[" + std::to_string(i) + "]";
    std::string text;
    double probability = -1;
    if (list[i].is_string()) {
      text = list[i].get<std::string>();
    } else if (list[i].is_object()) {
      Params p(list[i], params.file(), params.pathOf(key));
      text = p.string("rule");
      probability = p.positive("probability");
      p.finish();
    } else {
      params.fail(key, "expected a production: a string, or {\"rule\": ..., \"probability\": ...}, got " +
                           describeJson(list[i]));
    }
    text = normaliseTypography(text);
    try {
      productions.push_back(parseProduction(text, constants));
    } catch (const SyntaxError& e) {
      failSyntax(params, key, text, e);
    }
    productions.back().probability = probability;
  }
  return productions;
}

std::string thousands(uint64_t n) {
  std::string s = std::to_string(n);
  for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
  return s;
}

std::unique_ptr<Shape> finishPlant(const Params& params, BuildContext& context, PlantGeometry plant,
                                   const std::string& what, double generateSeconds) {
  Transform toWorld = readTransform(params, "transform");
  std::vector<Color> colors = readColors(params);
  uint64_t stored = 0;
  for (const PlantPiece& p : plant.pieces)
    stored += p.branchPoints.size() * sizeof(CurveVertex) * 2 + p.leafPositions.size() * sizeof(Vec3f) * 2 +
              p.leafIndices.size() * sizeof(uint32_t) * 2;
  stored += plant.parts.size() * (sizeof(PlantPart) + 2 * sizeof(Transform) + 64);  // the shape's copy
  context.reserveMemory(params, "", stored, what);
  if (plant.flattenedBranches() + plant.flattenedLeaves() == 0)
    params.fail("", what + " draws nothing (no F and no leaf)");
  std::unique_ptr<PlantShape> shape;
  try {
    shape = std::make_unique<PlantShape>(std::move(plant), toWorld, std::move(colors), what);
  } catch (const Error& e) {
    params.fail("", e.what());
  }
  // Nothing to see (branches of no width, no leaves), and nothing an area light could sample.
  if (!(shape->area() > 0))
    params.fail("", what + " has no surface: its branches have no width and it has no leaves");
  char figures[160];
  std::snprintf(figures, sizeof figures, "; generated in %.1f ms, Embree %.2f MiB built in %.1f ms",
                generateSeconds * 1e3, double(shape->memoryBytes()) / (1 << 20), shape->buildSeconds() * 1e3);
  context.note(params.path() + ": " + shape->describe() + figures);
  return shape;
}

std::unique_ptr<Shape> makeLSystem(const Params& params, BuildContext& context) {
  auto start = Clock::now();
  std::map<std::string, double> constants = readConstants(params);
  TurtleSettings turtle = readTurtle(params);
  DerivationLimits limits;
  limits.maxModules = uint64_t(params.integer("max_modules", 20'000'000, 1));
  Word word;
  std::string what;
  int iterations = 0;
  if (params.has("timed")) {
    for (const char* key : {"axiom", "productions", "iterations", "seed"})
      if (params.has(key)) params.fail(key, "a timed system takes its axiom and productions in 'timed'");
    Params timed = params.object("timed");
    std::string axiomText = timed.string("axiom");
    std::vector<TimedLetter> axiom;
    try {
      axiom = parseTimedWord(axiomText);
    } catch (const SyntaxError& e) {
      failSyntax(timed, "axiom", axiomText, e);
    }
    std::vector<TimedProduction> productions;
    if (timed.has("productions")) {
      const Json& list = timed.raw("productions");
      if (!list.is_array()) timed.fail("productions", "expected a list of strings");
      for (size_t i = 0; i < list.size(); ++i) {
        std::string key = "productions[" + std::to_string(i) + "]";
        if (!list[i].is_string()) timed.fail(key, "expected a string \"(a, terminal age) -> (b, age)...\"");
        std::string text = normaliseTypography(list[i].get<std::string>());
        try {
          productions.push_back(parseTimedProduction(text));
        } catch (const SyntaxError& e) {
          failSyntax(timed, key, text, e);
        }
      }
    }
    double time = timed.nonNegative("time", 0.0) + context.frame() * timed.nonNegative("time_per_frame", 0.0);
    // The interpretation of each letter: a parametric word in (age, terminal, time).
    std::map<std::string, Production> drawing;
    if (timed.has("interpretation")) {
      Params table = timed.object("interpretation");
      const std::string head = "X(age,terminal,time) -> ";
      for (const std::string& letter : table.keys()) {
        std::string word = normaliseTypography(table.string(letter));
        try {
          drawing[letter] = parseProduction(head + word, constants);
        } catch (const SyntaxError& e) {
          // The key in the message (Error makes it printable): a letter's name is any JSON string.
          size_t column = e.offset >= head.size() ? e.offset - head.size() + 1 : 1;
          table.fail("", quotedToken(letter) + ": " + e.message + " at column " + std::to_string(column) +
                             " of \"" + word + "\"");
        }
      }
      table.finish();
    }
    timed.finish();
    std::vector<TimedLetter> letters;
    try {
      TimedSystem system(std::move(axiom), std::move(productions));
      letters = system.derive(time, limits.maxModules);
      for (const TimedLetter& l : letters) {
        auto d = drawing.find(l.name);
        if (d == drawing.end()) {
          if (l.name.size() == 1) word.append(l.name[0]);
          continue;
        }
        double terminal = system.terminalAge(l.name);
        double actuals[3] = {l.age, std::isfinite(terminal) ? terminal : l.age, time};
        std::vector<double> values;
        for (const Production::Out& out : d->second.successor) {
          values.resize(out.parameters.size());
          for (size_t k = 0; k < values.size(); ++k) values[k] = out.parameters[k].evaluate(actuals);
          word.append(out.symbol, values.data(), values.size());
        }
        if (word.size() > limits.maxModules) throw Error("the drawn word has more than max_modules modules");
      }
    } catch (const Error& e) {
      params.fail("timed", e.what());
    }
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "tDOL-system at time %g: %zu letters", time, letters.size());
    what = buffer;
  } else {
    std::string axiomText = normaliseTypography(params.string("axiom"));
    Word axiom;
    try {
      axiom = parseWord(axiomText, constants);
    } catch (const SyntaxError& e) {
      failSyntax(params, "axiom", axiomText, e);
    }
    std::vector<Production> productions = readProductions(params, constants);
    iterations = params.integer("iterations", 0, 0);
    if (iterations > 1000)
      params.fail("iterations", "at most 1000 derivation steps, got " + std::to_string(iterations));
    uint64_t seed = uint64_t(params.integer("seed", 0, 0));
    try {
      word = LSystem(std::move(axiom), std::move(productions), seed).derive(iterations, limits);
    } catch (const Error& e) {
      params.fail("iterations", e.what());
    }
    what = "L-system of " + std::to_string(iterations) + (iterations == 1 ? " step, " : " steps, ") +
           thousands(word.size()) + (word.size() == 1 ? " module" : " modules");
  }
  TurtleStats stats;
  PlantGeometry plant;
  try {
    plant = interpretWord(word, turtle, &stats);
  } catch (const Error& e) {
    params.fail(params.has("timed") ? "timed"
                : iterations > 0    ? "productions"
                                    : "axiom",
                std::string(iterations > 0 ? "the derived word: " : "") + e.what());
  }
  return finishPlant(params, context, std::move(plant), what, secondsSince(start));
}

std::unique_ptr<Shape> makeTree(const Params& params, BuildContext& context) {
  auto start = Clock::now();
  FractalTreeSettings s;
  s.depth = params.integer("depth", 5, 0);
  // The construction recurses once a level; and past 64 similar copies are below float's
  // resolution of the trunk (a scale of 1/2 a level: 2^-64).
  if (s.depth > 64) params.fail("depth", "at most 64 levels, got " + std::to_string(s.depth));
  s.length = params.positive("length", 1.0);
  s.radius = params.positive("radius", 0.05);
  s.taper = params.nonNegative("taper", 1.0);
  s.leafSize = params.nonNegative("leaf_size", 0.0);
  s.instancing = params.boolean("instancing", true);
  s.minPrimitives = uint64_t(params.integer("instance_min_primitives", 1024, 1));
  s.maxBranches = uint64_t(params.integer("max_branches", 20'000'000, 1));
  std::vector<Params> generator = params.objects("generator");
  if (generator.empty()) params.fail("generator", "a fractal tree needs at least one generator branch");
  for (const Params& g : generator) {
    GeneratorBranch b;
    b.start = g.vec3d("start");
    b.end = g.vec3d("end");
    b.roll = g.number("roll", 0.0);
    b.replace = g.boolean("replace", true);
    if (!(length(b.end - b.start) > 0)) g.fail("end", "a generator branch must have a length (end != start)");
    g.finish();
    s.generator.push_back(b);
  }
  PlantGeometry plant;
  try {
    plant = buildFractalTree(s);
  } catch (const Error& e) {
    params.fail("depth", e.what());
  }
  std::string what = "fractal tree of depth " + std::to_string(s.depth) + ", generator of " +
                     std::to_string(s.generator.size()) + " branches";
  return finishPlant(params, context, std::move(plant), what, secondsSince(start));
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "lsystem", makeLSystem);
LANCER_REGISTER_TYPE(Shape, "tree", makeTree);

}  // namespace lancer
