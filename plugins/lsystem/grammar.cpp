#include "plugins/lsystem/grammar.h"

#include <cctype>
#include <cstdio>

#include "core/error.h"
#include "plugins/lsystem/text.h"

namespace lancer::lsystem {
namespace {

bool isSymbol(char c) {
  unsigned char u = static_cast<unsigned char>(c);
  return u > ' ' && u < 127 && c != '(' && c != ')' && c != ',';
}

// The end of an argument: the next ',' or ')' at depth zero.
size_t argumentEnd(const std::string& s, size_t i, size_t end) {
  int depth = 0;
  for (; i < end; ++i) {
    if (s[i] == '(')
      ++depth;
    else if (s[i] == ')') {
      if (depth == 0) return i;
      --depth;
    } else if (s[i] == ',' && depth == 0)
      return i;
  }
  throw SyntaxError{end, "expected ')'"};
}

// Splits "(e1, e2, ...)" starting at s[i] == '(' into argument ranges; returns past ')'.
size_t splitArguments(const std::string& s, size_t i, size_t end,
                      std::vector<std::pair<size_t, size_t>>& args) {
  ++i;
  for (;;) {
    size_t stop = argumentEnd(s, i, end);
    args.push_back({i, stop});
    if (s[stop] == ')') return stop + 1;
    i = stop + 1;
  }
}

}  // namespace

void Word::append(char symbol, const double* values, size_t count) {
  Module m;
  m.symbol = symbol;
  m.parameterCount = uint8_t(count);
  if (count && parameters.size() + count > 0xffffffffull)
    throw Error("a word of more than 2^32 parameters (lower 'iterations', or 'max_modules')");
  m.firstParameter = uint32_t(parameters.size());
  parameters.insert(parameters.end(), values, values + count);
  modules.push_back(m);
}

std::string Word::str() const {
  std::string out;
  char buffer[32];
  for (const Module& m : modules) {
    out += m.symbol;
    if (!m.parameterCount) continue;
    for (int k = 0; k < m.parameterCount; ++k) {
      std::snprintf(buffer, sizeof buffer, "%.6g", parametersOf(m)[k]);
      out += (k ? "," : "(") + std::string(buffer);
    }
    out += ')';
  }
  return out;
}

size_t Word::count(char symbol) const {
  size_t n = 0;
  for (const Module& m : modules) n += m.symbol == symbol;
  return n;
}

std::string normaliseTypography(const std::string& text) {
  static const std::pair<const char*, const char*> replacements[] = {
      {"\xe2\x88\x92", "-"},   // − U+2212
      {"\xe2\x88\xa7", "^"},   // ∧ U+2227
      {"\xe2\x80\x99", "'"},   // ’ U+2019
      {"\xe2\x80\xb2", "'"},   // ′ U+2032
      {"\xe2\x86\x92", "->"},  // → U+2192
  };
  std::string out;
  for (size_t i = 0; i < text.size();) {
    bool replaced = false;
    for (const auto& [utf8, ascii] : replacements)
      if (text.compare(i, 3, utf8) == 0) {
        out += ascii;
        i += 3;
        replaced = true;
        break;
      }
    if (!replaced) out += text[i++];
  }
  return out;
}

Word parseWord(const std::string& text, const std::map<std::string, double>& constants) {
  Word word;
  size_t end = text.size();
  for (size_t i = skipSpaces(text, 0, end); i < end; i = skipSpaces(text, i, end)) {
    if (!isSymbol(text[i]))
      throw SyntaxError{i, quotedToken(std::string(1, text[i])) + " is not a module symbol"};
    char symbol = text[i++];
    std::vector<double> values;
    if (i < end && text[i] == '(') {
      std::vector<std::pair<size_t, size_t>> args;
      i = splitArguments(text, i, end, args);
      for (auto [b, e] : args)
        values.push_back(Expression::parse(text, b, e, {}, constants).evaluate(nullptr));
      if (values.size() > 255) throw SyntaxError{i, "more than 255 parameters"};
    }
    word.append(symbol, values.data(), values.size());
  }
  return word;
}

Production parseProduction(const std::string& text, const std::map<std::string, double>& constants) {
  Production p;
  p.text = text;
  size_t arrow = text.find("->");
  if (arrow == std::string::npos) throw SyntaxError{0, "expected 'predecessor -> successor'"};
  size_t end = text.size();
  size_t i = skipSpaces(text, 0, arrow);
  if (i == arrow || !isSymbol(text[i])) throw SyntaxError{i, "expected the predecessor's symbol"};
  p.symbol = text[i++];
  if (i < arrow && text[i] == '(') {
    std::vector<std::pair<size_t, size_t>> args;
    i = splitArguments(text, i, arrow, args);
    for (auto [b, e] : args) {
      size_t s = skipSpaces(text, b, e), t = e;
      while (t > s && std::isspace(static_cast<unsigned char>(text[t - 1]))) --t;
      std::string name = text.substr(s, t - s);
      bool ok = isName(name);
      if (!ok) throw SyntaxError{s, "a formal parameter must be a name"};
      for (const std::string& f : p.formals)
        if (f == name) throw SyntaxError{s, "parameter '" + name + "' is declared twice"};
      p.formals.push_back(name);
    }
  }
  i = skipSpaces(text, i, arrow);
  if (i < arrow && text[i] == ':') {
    p.condition = Expression::parse(text, i + 1, arrow, p.formals, constants);
    p.hasCondition = true;
  } else if (i != arrow) {
    throw SyntaxError{i, "expected ':' (a condition) or '->' after the predecessor"};
  }
  for (i = skipSpaces(text, arrow + 2, end); i < end; i = skipSpaces(text, i, end)) {
    if (!isSymbol(text[i]))
      throw SyntaxError{i, quotedToken(std::string(1, text[i])) + " is not a module symbol"};
    Production::Out out;
    out.symbol = text[i++];
    if (i < end && text[i] == '(') {
      std::vector<std::pair<size_t, size_t>> args;
      i = splitArguments(text, i, end, args);
      for (auto [b, e] : args) out.parameters.push_back(Expression::parse(text, b, e, p.formals, constants));
      if (out.parameters.size() > 255) throw SyntaxError{i, "more than 255 parameters"};
    }
    p.successor.push_back(std::move(out));
  }
  return p;
}

LSystem::LSystem(Word axiom, std::vector<Production> productions, uint64_t seed)
    : axiom_(std::move(axiom)), productions_(std::move(productions)), bySymbol_(256), seed_(seed) {
  for (const Production& p : productions_) bySymbol_[static_cast<unsigned char>(p.symbol)].push_back(&p);
}

const Production* LSystem::choose(const Word& word, const Module& m, int step, size_t index) const {
  const auto& candidates = bySymbol_[static_cast<unsigned char>(m.symbol)];
  if (candidates.empty()) return nullptr;
  const double* actuals = word.parametersOf(m);
  // Two passes over the productions that match: their weights, then the draw.
  auto matches = [&](const Production* p) {
    return p->formals.size() == m.parameterCount && !(p->hasCondition && p->condition.evaluate(actuals) == 0);
  };
  double weights = 0;
  const Production* last = nullptr;
  for (const Production* p : candidates) {
    if (!matches(p)) continue;
    if (p->probability < 0) return p;  // deterministic: the first that matches
    weights += p->probability;
    last = p;
  }
  if (!last || !(weights > 0)) return nullptr;
  uint64_t h = hashStep(hashStep(hashStep(seed_) ^ uint64_t(step)) ^ uint64_t(index));
  double u = double(h >> 11) * 0x1.0p-53 * weights;
  for (const Production* p : candidates) {
    if (p->probability < 0 || !matches(p)) continue;
    u -= p->probability;
    if (u < 0) return p;
  }
  return last;
}

Word LSystem::rewrite(const Word& word, int step, const DerivationLimits& limits) const {
  Word next;
  next.modules.reserve(word.size() * 2);
  std::vector<double> values;
  for (size_t i = 0; i < word.size(); ++i) {
    const Module& m = word.modules[i];
    const Production* p = choose(word, m, step, i);
    if (!p) {
      next.append(m.symbol, word.parametersOf(m), m.parameterCount);
    } else {
      const double* actuals = word.parametersOf(m);
      for (const Production::Out& out : p->successor) {
        values.resize(out.parameters.size());
        for (size_t k = 0; k < values.size(); ++k) values[k] = out.parameters[k].evaluate(actuals);
        next.append(out.symbol, values.data(), values.size());
      }
    }
    if (next.size() > limits.maxModules)
      throw Error("derivation step " + std::to_string(step + 1) + " makes a word of more than " +
                  std::to_string(limits.maxModules) +
                  " modules (lower 'iterations', or raise 'max_modules')");
  }
  return next;
}

Word LSystem::derive(int steps, const DerivationLimits& limits) const {
  Word word = axiom_;
  // A word that does not grow can still be rewritten for long: the modules rewritten in
  // all are bounded too (16 words of the longest allowed).
  uint64_t rewritten = 0;
  for (int k = 0; k < steps; ++k) {
    rewritten += word.size();
    if (rewritten > 16 * limits.maxModules)
      throw Error("the derivation rewrites more than " + std::to_string(16 * limits.maxModules) +
                  " modules in all by step " + std::to_string(k + 1) + " (lower 'iterations')");
    word = rewrite(word, k, limits);
  }
  return word;
}

}  // namespace lancer::lsystem
