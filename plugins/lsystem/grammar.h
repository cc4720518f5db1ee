// Bracketed, stochastic and parametric OL-systems (seed 3.7.3.2; Prusinkiewicz and
// Lindenmayer, The Algorithmic Beauty of Plants (ABOP), 1990, sections 1.6-1.10).
//
// A word is a list of modules; a module is a symbol (one character) with zero or more
// real parameters: F, A(1,0.5). An OL-system is an axiom (the initial word, or tree: its
// brackets make an axial tree) and productions. A production
//     predecessor [: condition] -> successor         ("→" is accepted for "->")
// replaces a module whose symbol and number of parameters match the predecessor and whose
// parameters satisfy the condition (expression.h); the successor's parameters are
// expressions in the predecessor's formal parameters:
//     A(l,w) : l > 0.1 -> F(l) [ +(30) A(l*0.7, w*0.7) ] A(l*0.9, w)
// One derivation step rewrites every module of the word at once (T1 => T2 of the seed),
// in parallel and independently: context-free. A module that no production matches is
// kept as it is.
//
// Several productions with the same predecessor: the first that matches is applied
// (ABOP's rule for parametric systems), unless they carry probabilities: then one of
// those that match is drawn, with probability in proportion to its weight (a stochastic
// OL-system, ABOP 1.7). The draw for the module at index i of the word at step k is a
// hash of (seed, k, i): a derivation is a function of its seed alone.
//
// Typography of the seed and of ABOP is read as ASCII: "−" as '-', "∧" as '^', "’" and
// "′" as the apostrophe, "→" as "->".
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "plugins/lsystem/expression.h"

namespace lancer::lsystem {

struct Module {
  char symbol = 0;
  uint8_t parameterCount = 0;
  uint32_t firstParameter = 0;  // into Word::parameters
};

struct Word {
  std::vector<Module> modules;
  std::vector<double> parameters;

  size_t size() const { return modules.size(); }
  const double* parametersOf(const Module& m) const { return parameters.data() + m.firstParameter; }
  void append(char symbol, const double* values = nullptr, size_t count = 0);
  // "F(1.5)[+A]": parameters printed with up to 6 significant digits.
  std::string str() const;
  // The number of modules with this symbol.
  size_t count(char symbol) const;
};

// Unicode typography to ASCII (see above).
std::string normaliseTypography(const std::string& text);

// A word of modules whose parameters are constant expressions ("A(1, 2/3)F"); throws
// SyntaxError with an offset into text.
Word parseWord(const std::string& text, const std::map<std::string, double>& constants);

struct Production {
  char symbol = 0;
  std::vector<std::string> formals;
  bool hasCondition = false;
  Expression condition;
  double probability = -1;  // < 0: not stochastic
  struct Out {
    char symbol;
    std::vector<Expression> parameters;
  };
  std::vector<Out> successor;
  std::string text;  // as written, for messages
};

// "A(l,w) : l > 1 -> F(l)[+A(l/2,w)]"; throws SyntaxError with an offset into text.
Production parseProduction(const std::string& text, const std::map<std::string, double>& constants);

struct DerivationLimits {
  uint64_t maxModules = 20'000'000;  // a word longer than this is an error
};

class LSystem {
 public:
  LSystem(Word axiom, std::vector<Production> productions, uint64_t seed);

  // The word after n steps. Throws lancer::Error("...") with the step and the word's length
  // when it would exceed the limits, or when the modules rewritten in all would exceed 16
  // times maxModules (a word that does not grow, rewritten for very many steps).
  Word derive(int steps, const DerivationLimits& limits = {}) const;
  // One step.
  Word rewrite(const Word& word, int step, const DerivationLimits& limits = {}) const;

  const Word& axiom() const { return axiom_; }

 private:
  const Production* choose(const Word& word, const Module& m, int step, size_t index) const;

  Word axiom_;
  std::vector<Production> productions_;
  std::vector<std::vector<const Production*>> bySymbol_;  // 256 lists
  uint64_t seed_;
};

}  // namespace lancer::lsystem
