// Arithmetic on the parameters of a parametric L-system's modules (ABOP, section 1.10):
// the actual parameters of a successor, F(l*0.7), and the condition of a production,
// A(l,w) : l > 1 && w < 0.2 -> ...
//
// Grammar (recursive descent; positions count from 1 in the production's text):
//   expression := or
//   or         := and ('||' and)*
//   and        := compare ('&&' compare)*
//   compare    := sum (('<' | '<=' | '>' | '>=' | '==' | '!=') sum)?
//   sum        := product (('+' | '-') product)*
//   product    := unary (('*' | '/') unary)*
//   unary      := ('-' | '+' | '!') unary | power
//   power      := primary ('^' unary)?          right-associative
//   primary    := number | name | name '(' expression (',' expression)* ')' | '(' expression ')'
//   functions  := sin cos tan (degrees) sqrt abs exp log floor (one argument), min max (two)
// A name is one of the production's formal parameters or a constant of the system's
// "constants" table. Truth is non-zero; comparisons give 1 or 0.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace lancer::lsystem {

// What parsing throws: the 0-based offset in the text and the message.
struct SyntaxError {
  size_t offset;
  std::string message;
};

class Expression {
 public:
  // Parses text[begin, end); names resolve to indices of `formals` (the values given to
  // evaluate) or to `constants`. Throws SyntaxError with an offset into text.
  static Expression parse(const std::string& text, size_t begin, size_t end,
                          const std::vector<std::string>& formals,
                          const std::map<std::string, double>& constants);

  double evaluate(const double* actuals) const;
  // A constant expression (no formal parameters) has its value here.
  bool constant() const { return code_.size() == 1 && code_[0].op == Op::Const; }

  enum class Op : unsigned char {
    Const,
    Arg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Neg,
    Not,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
    Sin,
    Cos,
    Tan,
    Sqrt,
    Abs,
    Exp,
    Log,
    Floor,
    Min,
    Max
  };
  struct Instr {
    Op op;
    double value = 0;  // Const: the number; Arg: the parameter's index
  };

 private:
  friend class ExpressionParser;
  std::vector<Instr> code_;
  int maxStack_ = 0;
};

}  // namespace lancer::lsystem
