#include "plugins/lsystem/timed.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "core/error.h"
#include "plugins/lsystem/expression.h"
#include "plugins/lsystem/text.h"

namespace lancer::lsystem {
namespace {

bool isNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

// "(name, number)" at s[i] == '('; returns past ')'.
size_t parseLetter(const std::string& s, size_t i, TimedLetter& out) {
  size_t start = i = skipSpaces(s, i + 1, s.size());
  if (i < s.size() && !isNameChar(s[i]) && s[i] != ',' && s[i] != ')' &&
      !std::isspace(static_cast<unsigned char>(s[i])))
    ++i;  // a one-character letter that is a turtle symbol, "(F,0)"
  else
    while (i < s.size() && isNameChar(s[i])) ++i;
  if (i == start) throw SyntaxError{start, "expected a letter's name"};
  out.name = s.substr(start, i - start);
  i = skipSpaces(s, i, s.size());
  if (i >= s.size() || s[i] != ',')
    throw SyntaxError{i, "expected ',' and the age of " + quotedToken(out.name)};
  i = skipSpaces(s, i + 1, s.size());
  const char* begin = s.c_str() + i;
  char* stop = nullptr;
  out.age = std::strtod(begin, &stop);
  if (stop == begin || !std::isfinite(out.age) || out.age < 0)
    throw SyntaxError{i, "expected a finite age of at least 0 for " + quotedToken(out.name)};
  i = skipSpaces(s, i + size_t(stop - begin), s.size());
  if (i >= s.size() || s[i] != ')') throw SyntaxError{i, "expected ')'"};
  return i + 1;
}

std::vector<TimedLetter> parseWordRange(const std::string& s, size_t i, size_t end) {
  std::vector<TimedLetter> word;
  for (i = skipSpaces(s, i, s.size()); i < end; i = skipSpaces(s, i, s.size())) {
    TimedLetter letter;
    if (s[i] == '(') {
      i = parseLetter(s, i, letter);
      if (i > end) throw SyntaxError{end, "expected ')'"};
    } else if (s[i] == ')' || s[i] == ',') {
      throw SyntaxError{i, "unexpected " + quotedToken(std::string(1, s[i]))};
    } else {
      letter.name = std::string(1, s[i++]);
    }
    word.push_back(std::move(letter));
  }
  return word;
}

}  // namespace

std::vector<TimedLetter> parseTimedWord(const std::string& text) {
  return parseWordRange(text, 0, text.size());
}

TimedProduction parseTimedProduction(const std::string& text) {
  size_t arrow = text.find("->");
  if (arrow == std::string::npos) throw SyntaxError{0, "expected '(letter, terminal age) -> successor'"};
  size_t i = skipSpaces(text, 0, text.size());
  if (i >= arrow || text[i] != '(') throw SyntaxError{i, "expected '(letter, terminal age)'"};
  TimedLetter head;
  i = skipSpaces(text, parseLetter(text, i, head), text.size());
  if (i != arrow) throw SyntaxError{i, "expected '->'"};
  TimedProduction p;
  p.letter = head.name;
  p.terminalAge = head.age;
  p.successor = parseWordRange(text, arrow + 2, text.size());
  return p;
}

std::string timedWordString(const std::vector<TimedLetter>& word) {
  std::string out;
  char buffer[64];
  for (const TimedLetter& l : word) {
    std::snprintf(buffer, sizeof buffer, "%.6g", l.age);
    out += "(" + l.name + "," + buffer + ")";
  }
  return out;
}

TimedSystem::TimedSystem(std::vector<TimedLetter> axiom, std::vector<TimedProduction> productions)
    : axiom_(std::move(axiom)) {
  for (TimedProduction& p : productions) {
    std::string letter = p.letter;
    if (!productions_.emplace(letter, std::move(p)).second)
      throw Error("two productions for the letter " + quotedToken(letter) +
                  " (a tDOL-system is deterministic)");
  }
  // Every new letter must live for a positive time, or a derivation would divide for ever
  // at one instant.
  for (const auto& [name, p] : productions_)
    for (const TimedLetter& b : p.successor) {
      double beta = terminalAge(b.name);
      if (!(b.age < beta))
        throw Error("the production of " + quotedToken(name) + " gives " + quotedToken(b.name) +
                    " the initial age " + formatNumber(b.age) + ", not below its terminal age " +
                    formatNumber(beta) + " (its lifetime must be positive)");
    }
  for (const TimedLetter& a : axiom_)
    if (a.age > terminalAge(a.name))
      throw Error("the axiom's " + quotedToken(a.name) + " is older (" + formatNumber(a.age) +
                  ") than its terminal age " + formatNumber(terminalAge(a.name)));
}

double TimedSystem::terminalAge(const std::string& letter) const {
  auto p = productions_.find(letter);
  return p == productions_.end() ? std::numeric_limits<double>::infinity() : p->second.terminalAge;
}

std::vector<TimedLetter> TimedSystem::derive(double t, size_t maxLetters) const {
  if (!(t >= 0) || !std::isfinite(t))
    throw Error("the time of a tDOL-system must be a finite number of at least 0");
  std::vector<TimedLetter> out;
  // Pending (letter, local age, time left), the next to expand on top: axiom 1 keeps the
  // order of the word, axiom 3 replaces a letter by its successors in place.
  struct Pending {
    const TimedLetter* letter;
    double age, time;
  };
  std::vector<Pending> stack;
  size_t divisions = 0;
  for (size_t i = axiom_.size(); i-- > 0;) stack.push_back({&axiom_[i], axiom_[i].age, t});
  while (!stack.empty()) {
    Pending p = stack.back();
    stack.pop_back();
    auto production = productions_.find(p.letter->name);
    if (production == productions_.end() || p.age + p.time <= production->second.terminalAge) {
      out.push_back({p.letter->name, p.age + p.time});  // axiom 2
      if (out.size() > maxLetters)
        throw Error("the tDOL-system has more than " + std::to_string(maxLetters) + " letters at time " +
                    formatNumber(t) + " (lower 'time', or raise 'max_modules')");
      continue;
    }
    const TimedProduction& q = production->second;
    double left = p.time - (q.terminalAge - p.age);  // axiom 3
    // Lifetimes are positive, so time runs out; but a lifetime below the rounding of the
    // time left would divide for ever at one instant, and a tiny one for very long. (An
    // axiom letter at its terminal age divides at once: its successors then take time.)
    if (q.terminalAge > p.age && !(left < p.time))
      throw Error(quotedToken(p.letter->name) + " lives too short a time (" +
                  formatNumber(q.terminalAge - p.age) + ") to be seen at time " + formatNumber(t));
    if (++divisions > 4 * maxLetters)
      throw Error("the tDOL-system divides more than " + std::to_string(4 * maxLetters) + " times by time " +
                  formatNumber(t) + " (lower 'time', or lengthen the lifetimes)");
    for (size_t i = q.successor.size(); i-- > 0;)
      stack.push_back({&q.successor[i], q.successor[i].age, left});
    if (stack.size() > maxLetters)
      throw Error("the tDOL-system has more than " + std::to_string(maxLetters) + " letters");
  }
  return out;
}

}  // namespace lancer::lsystem
