// A small expression language for implicit surfaces F(x, y, z), compiled to a stack
// program and evaluated either on doubles or on dual numbers (forward-mode automatic
// differentiation: value and gradient in one pass, exact up to rounding).
//
// Grammar (recursive descent, one function per rule; columns count from 1):
//   expression := term (('+' | '-') term)*
//   term       := unary (('*' | '/') unary)*
//   unary      := ('-' | '+') unary | power
//   power      := primary ('^' unary)?        right-associative: 2^3^2 = 2^9; -x^2 = -(x^2)
//   primary    := number | 'x' | 'y' | 'z' | name '(' expression (',' expression)* ')'
//               | '(' expression ')'
//   number     := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits], or '.' digits ...
//   functions  := sqrt abs sin cos exp (one argument), min max (two)
// Constant sub-expressions are folded; a constant integer exponent becomes repeated
// multiplication (exact, and defined for negative bases).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/math/vec.h"

namespace lancer::implicit {

// What parse() throws: the 1-based column of the offending character and the message.
struct ParseError {
  int column;
  std::string message;
};

// A value and its gradient with respect to (x, y, z).
struct Dual {
  double v = 0;
  Vec3d g;
};

class Expression {
 public:
  static Expression parse(const std::string& text);

  double value(const Vec3d& p) const { return run<double>(p.x, p.y, p.z); }
  // F and grad F at p, by forward-mode differentiation.
  Dual dual(const Vec3d& p) const {
    return run<Dual>(Dual{p.x, {1, 0, 0}}, Dual{p.y, {0, 1, 0}}, Dual{p.z, {0, 0, 1}});
  }
  size_t size() const { return code_.size(); }

  enum class Op : uint8_t {
    Const, X, Y, Z, Add, Sub, Mul, Div, Neg, PowInt, Pow, Sqrt, Abs, Sin, Cos, Exp, Min, Max
  };
  struct Instr {
    Op op;
    double value = 0;  // Const: the number; PowInt: the exponent
  };
  static constexpr int kMaxStack = 64;

 private:
  friend class Parser;
  template <typename N>
  N run(const N& x, const N& y, const N& z) const;

  std::vector<Instr> code_;
};

}  // namespace lancer::implicit
