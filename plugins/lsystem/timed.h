// Timed DOL-systems (tDOL-systems, seed 3.7.3.3; ABOP section 6.2): letters with ages,
// and growth that runs continuously in time.
//
// A tDOL-system G = (V, ω, P) has words of timed letters (a, τ) in (V × R)+. A production
//     (a, β) -> (b1, α1) ... (bn, αn)
// gives a its terminal age β and each new letter bi its initial age αi; every lifetime
// β(bi) − αi must be positive. The derivation function D(word, t), t the global time
// since ω, follows the seed's three axioms:
//   1) D((a1,τ1)...(an,τn), t) = D((a1,τ1), t) ... D((an,τn), t): letters are independent;
//   2) D((a,τ), t) = (a, τ + t)                           if τ + t <= β
//      (a letter ages up to its terminal age; the seed prints "=", read as "<=": an age
//      never exceeds the terminal age);
//   3) D((a,τ), t) = D((b1,α1)...(bn,αn), t − (β − τ))  if τ + t > β
//      (at its terminal age a letter divides, and the time left goes to its successors).
// A letter without a production ages for ever. D is evaluated with an explicit stack,
// not by recursion. The seed's example (ω = (a_r,0), the four productions of lifetime 1)
// gives at t = 2.75: (b_l,0.75) (a_r,0.75) (a_r,0.75).
//
// Text: a timed word is a list of "(name, age)"; a character outside parentheses (a turtle
// symbol such as '[', '+') is a letter of age 0 without a production. Names are letters,
// digits and '_'. A production reads "(a_r, 1) -> (a_l, 0)(b_r, 0)".
#pragma once
#include <map>
#include <string>
#include <vector>

namespace lancer::lsystem {

struct TimedLetter {
  std::string name;
  double age = 0;
};

struct TimedProduction {
  std::string letter;
  double terminalAge = 0;
  std::vector<TimedLetter> successor;
};

// "(a_l,0)(b_r,0)"; throws SyntaxError (expression.h) with an offset into text.
std::vector<TimedLetter> parseTimedWord(const std::string& text);
// "(a_r,1) -> (a_l,0)(b_r,0)".
TimedProduction parseTimedProduction(const std::string& text);
// "(b_l,0.75)(a_r,0.75)", ages with up to 6 significant digits.
std::string timedWordString(const std::vector<TimedLetter>& word);

class TimedSystem {
 public:
  // Throws lancer::Error for two productions of one letter, a non-positive lifetime, or an
  // axiom letter older than its terminal age.
  TimedSystem(std::vector<TimedLetter> axiom, std::vector<TimedProduction> productions);

  // D(ω, t); throws lancer::Error past maxLetters letters.
  std::vector<TimedLetter> derive(double t, size_t maxLetters = 20'000'000) const;
  // The terminal age of a letter (infinity without a production).
  double terminalAge(const std::string& letter) const;

 private:
  std::vector<TimedLetter> axiom_;
  std::map<std::string, TimedProduction> productions_;
};

}  // namespace lancer::lsystem
