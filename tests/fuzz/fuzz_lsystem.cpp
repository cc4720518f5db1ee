// The L-system grammar and the turtle (plugins/lsystem) on text: the first line an axiom,
// the second the number of derivation steps (at most 8), then one production a line,
// optionally led by its probability ("0.3 F -> F[+F]F"). The word is derived with a cap
// of 200,000 modules and drawn. A plant keeps the turtle's promises (finite points,
// radii >= 0, three indices a leaf triangle, in range, parts naming pieces), or the input
// ends in one line of error.
//
// fuzz-seeds: tests/fuzz/lsystem_seeds/*.lsys
// fuzz-sources: plugins/lsystem/expression.cpp plugins/lsystem/grammar.cpp plugins/lsystem/turtle.cpp core/error.cpp core/math/transform.cpp
// fuzz-link: none
// fuzz-options: -max_len=4096
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "plugins/lsystem/grammar.h"
#include "plugins/lsystem/turtle.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult([&] {
    using namespace lancer::lsystem;
    using lancer::fuzz::bug;
    std::istringstream lines(text);
    std::string axiomText, stepsText, line;
    std::getline(lines, axiomText);
    std::getline(lines, stepsText);
    int steps = std::atoi(stepsText.c_str());
    steps = steps < 0 ? 0 : steps > 8 ? 8 : steps;
    try {
      Word axiom = parseWord(normaliseTypography(axiomText), {{"k", 2}});
      std::vector<Production> productions;
      while (std::getline(lines, line)) {
        double probability = -1;
        char* end = nullptr;
        double p = std::strtod(line.c_str(), &end);
        if (end != line.c_str() && std::isfinite(p) && p > 0) {
          probability = p;
          line = line.substr(size_t(end - line.c_str()));
        }
        productions.push_back(parseProduction(normaliseTypography(line), {{"k", 2}}));
        productions.back().probability = probability;
      }
      DerivationLimits limits;
      limits.maxModules = 200'000;
      Word word = LSystem(std::move(axiom), std::move(productions), 1).derive(steps, limits);
      TurtleSettings settings;
      settings.minModules = 4;
      PlantGeometry plant = interpretWord(word, settings);
      if (plant.parts.empty() || plant.parts[0].piece != 0) bug("part 0 is not the trunk's piece");
      for (const PlantPart& part : plant.parts)
        if (part.piece >= plant.pieces.size()) bug("a part names no piece");
      for (const PlantPiece& piece : plant.pieces) {
        if (piece.branchPoints.size() != 2 * piece.branchCount()) bug("a branch without two points");
        for (const lancer::CurveVertex& v : piece.branchPoints)
          if (!std::isfinite(v.p.x) || !std::isfinite(v.p.y) || !std::isfinite(v.p.z) || !(v.radius >= 0) ||
              !std::isfinite(v.radius))
            bug("a branch point that is not finite, or a negative radius");
        if (piece.leafIndices.size() != 3 * piece.leafCount()) bug("a leaf triangle without three indices");
        for (uint32_t i : piece.leafIndices)
          if (i >= piece.leafPositions.size()) bug("a leaf index out of range");
        for (const lancer::Vec3f& p : piece.leafPositions)
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            bug("a leaf point that is not finite");
      }
    } catch (const SyntaxError& e) {
      throw lancer::Error("syntax error at " + std::to_string(e.offset) + ": " + e.message);
    }
  });
  return 0;
}
