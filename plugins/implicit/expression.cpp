// The expression parser (recursive descent straight to a stack program) and the
// evaluator, on doubles and on dual numbers. See expression.h for the grammar.
#include "plugins/implicit/expression.h"

#include <cctype>
#include <cstdlib>

namespace lancer::implicit {

// ---- dual-number arithmetic: (v, g) with the chain rule ----
namespace {

inline Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.g + b.g}; }
inline Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.g - b.g}; }
inline Dual operator-(const Dual& a) { return {-a.v, -a.g}; }
inline Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.g * b.v + b.g * a.v}; }
inline Dual operator/(const Dual& a, const Dual& b) {
  return {a.v / b.v, (a.g * b.v - b.g * a.v) / (b.v * b.v)};
}

inline double value(double a) { return a; }
inline double value(const Dual& a) { return a.v; }
inline double constant(double c, double) { return c; }
inline Dual constant(double c, const Dual&) { return {c, {}}; }

inline double fsqrt(double a) { return std::sqrt(a); }
inline Dual fsqrt(const Dual& a) {
  double s = std::sqrt(a.v);
  return {s, s > 0 ? a.g / (2 * s) : Vec3d()};  // the cusp of sqrt at 0: take the zero subgradient
}
inline double fabs_(double a) { return std::abs(a); }
inline Dual fabs_(const Dual& a) { return a.v < 0 ? -a : a; }
inline double fsin(double a) { return std::sin(a); }
inline Dual fsin(const Dual& a) { return {std::sin(a.v), a.g * std::cos(a.v)}; }
inline double fcos(double a) { return std::cos(a); }
inline Dual fcos(const Dual& a) { return {std::cos(a.v), a.g * -std::sin(a.v)}; }
inline double fexp(double a) { return std::exp(a); }
inline Dual fexp(const Dual& a) {
  double e = std::exp(a.v);
  return {e, a.g * e};
}
inline double fmin_(double a, double b) { return std::min(a, b); }
inline Dual fmin_(const Dual& a, const Dual& b) { return b.v < a.v ? b : a; }
inline double fmax_(double a, double b) { return std::max(a, b); }
inline Dual fmax_(const Dual& a, const Dual& b) { return b.v > a.v ? b : a; }
inline double fpow(double a, double b) { return std::pow(a, b); }
inline Dual fpow(const Dual& a, const Dual& b) {
  double v = std::pow(a.v, b.v);
  Vec3d g = a.g * (b.v * std::pow(a.v, b.v - 1));
  if (a.v > 0) g += b.g * (std::log(a.v) * v);
  return {v, g};
}

template <typename N>
inline N powInt(const N& a, int n) {
  N r = constant(1.0, a), base = a;
  for (unsigned k = unsigned(n < 0 ? -n : n); k; k >>= 1) {  // square and multiply
    if (k & 1) r = r * base;
    if (k > 1) base = base * base;
  }
  return n < 0 ? constant(1.0, a) / r : r;
}

}  // namespace

template <typename N>
N Expression::run(const N& x, const N& y, const N& z) const {
  N stack[kMaxStack];
  int top = 0;
  for (const Instr& in : code_) {
    switch (in.op) {
      case Op::Const: stack[top++] = constant(in.value, x); break;
      case Op::X: stack[top++] = x; break;
      case Op::Y: stack[top++] = y; break;
      case Op::Z: stack[top++] = z; break;
      case Op::Add: --top; stack[top - 1] = stack[top - 1] + stack[top]; break;
      case Op::Sub: --top; stack[top - 1] = stack[top - 1] - stack[top]; break;
      case Op::Mul: --top; stack[top - 1] = stack[top - 1] * stack[top]; break;
      case Op::Div: --top; stack[top - 1] = stack[top - 1] / stack[top]; break;
      case Op::Pow: --top; stack[top - 1] = fpow(stack[top - 1], stack[top]); break;
      case Op::Min: --top; stack[top - 1] = fmin_(stack[top - 1], stack[top]); break;
      case Op::Max: --top; stack[top - 1] = fmax_(stack[top - 1], stack[top]); break;
      case Op::Neg: stack[top - 1] = -stack[top - 1]; break;
      case Op::PowInt: stack[top - 1] = powInt(stack[top - 1], int(in.value)); break;
      case Op::Sqrt: stack[top - 1] = fsqrt(stack[top - 1]); break;
      case Op::Abs: stack[top - 1] = fabs_(stack[top - 1]); break;
      case Op::Sin: stack[top - 1] = fsin(stack[top - 1]); break;
      case Op::Cos: stack[top - 1] = fcos(stack[top - 1]); break;
      case Op::Exp: stack[top - 1] = fexp(stack[top - 1]); break;
    }
  }
  return stack[0];
}

template double Expression::run<double>(const double&, const double&, const double&) const;
template Dual Expression::run<Dual>(const Dual&, const Dual&, const Dual&) const;

// ---- the parser ----
class Parser {
 public:
  explicit Parser(const std::string& text) : s_(text) {}

  Expression parse() {
    next();
    expression();
    if (tok_.kind != Kind::End) fail(tok_.column, "expected an operator, found " + found());
    if (maxDepth_ > Expression::kMaxStack) fail(1, "the expression is too deeply nested");
    return std::move(out_);
  }

 private:
  enum class Kind { Number, Name, Symbol, End };
  struct Token {
    Kind kind = Kind::End;
    std::string text;
    double number = 0;
    int column = 1;
  };
  using Op = Expression::Op;

  [[noreturn]] void fail(int column, const std::string& message) const {
    throw ParseError{column, "column " + std::to_string(column) + ": " + message};
  }

  std::string found() const {
    return tok_.kind == Kind::End ? "the end of the expression" : "'" + tok_.text + "'";
  }

  // The lexer: numbers, names, one-character symbols; spaces are skipped.
  void next() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    tok_ = Token();
    tok_.column = int(pos_) + 1;
    if (pos_ >= s_.size()) return;
    char c = s_[pos_];
    auto digit = [&](size_t i) { return i < s_.size() && std::isdigit(static_cast<unsigned char>(s_[i])); };
    if (digit(pos_) || (c == '.' && digit(pos_ + 1))) {
      size_t start = pos_;
      while (digit(pos_)) ++pos_;
      if (pos_ < s_.size() && s_[pos_] == '.') {
        ++pos_;
        while (digit(pos_)) ++pos_;
      }
      if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
        size_t e = pos_ + 1;
        if (e < s_.size() && (s_[e] == '+' || s_[e] == '-')) ++e;
        if (!digit(e)) fail(int(e) + 1, "expected the digits of an exponent");
        pos_ = e;
        while (digit(pos_)) ++pos_;
      }
      tok_.kind = Kind::Number;
      tok_.text = s_.substr(start, pos_ - start);
      tok_.number = std::strtod(tok_.text.c_str(), nullptr);
      return;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t start = pos_;
      auto word = [&](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
      while (pos_ < s_.size() && word(s_[pos_])) ++pos_;
      tok_.kind = Kind::Name;
      tok_.text = s_.substr(start, pos_ - start);
      return;
    }
    if (std::string("+-*/^(),").find(c) != std::string::npos) {
      tok_.kind = Kind::Symbol;
      tok_.text = std::string(1, c);
      ++pos_;
      return;
    }
    std::string shown = std::isprint(static_cast<unsigned char>(c)) ? std::string(1, c) : "\\x" + hex(c);
    fail(tok_.column, "unexpected character '" + shown + "'");
  }

  static std::string hex(char c) {
    const char* digits = "0123456789abcdef";
    unsigned char u = static_cast<unsigned char>(c);
    return {digits[u >> 4], digits[u & 15]};
  }

  bool symbol(char c) const { return tok_.kind == Kind::Symbol && tok_.text[0] == c; }

  // Emitting: every rule leaves exactly one value on the stack; `depth_` tracks the
  // stack height the program reaches. An operation whose operands are all constants is
  // folded into one constant.
  void emit(Op op, double value = 0) {
    out_.code_.push_back({op, value});
    if (op == Op::Const || op == Op::X || op == Op::Y || op == Op::Z)
      maxDepth_ = std::max(maxDepth_, ++depth_);
  }
  bool isConst(size_t at) const { return out_.code_.size() == at + 1 && out_.code_[at].op == Op::Const; }
  void unary(Op op, size_t operand) {
    auto& code = out_.code_;
    if (isConst(operand)) {
      double a = code[operand].value;
      code.pop_back();
      --depth_;
      Expression tmp;
      tmp.code_ = {{Op::Const, a}, {op, 0}};
      emit(Op::Const, tmp.value({0, 0, 0}));
      return;
    }
    code.push_back({op, 0});
  }
  void binary(Op op, size_t left, size_t right) {
    auto& code = out_.code_;
    if (right == left + 1 && isConst(right) && code[left].op == Op::Const) {
      Expression tmp;
      tmp.code_ = {code[left], code[right], {op, 0}};
      code.resize(left);
      depth_ -= 2;
      emit(Op::Const, tmp.value({0, 0, 0}));
      return;
    }
    code.push_back({op, 0});
    --depth_;
  }

  void expression() {
    // Each '(' and each function argument nests one level; a limit keeps the recursion
    // (and the evaluation stack) small.
    if (++nesting_ > 100) fail(tok_.column, "the expression is nested too deeply (more than 100 levels)");
    size_t left = out_.code_.size();
    term();
    while (symbol('+') || symbol('-')) {
      Op op = symbol('+') ? Op::Add : Op::Sub;
      next();
      size_t right = out_.code_.size();
      term();
      binary(op, left, right);
    }
    --nesting_;
  }

  void term() {
    size_t left = out_.code_.size();
    unaryRule();
    while (symbol('*') || symbol('/')) {
      Op op = symbol('*') ? Op::Mul : Op::Div;
      next();
      size_t right = out_.code_.size();
      unaryRule();
      binary(op, left, right);
    }
  }

  void unaryRule() {
    bool negate = false;  // a run of signs, read in a loop: -(-x) is x
    while (symbol('-') || symbol('+')) {
      negate ^= symbol('-');
      next();
    }
    size_t operand = out_.code_.size();
    power();
    if (negate) unary(Op::Neg, operand);
  }

  void power() {
    size_t base = out_.code_.size();
    primary();
    if (!symbol('^')) return;
    next();
    size_t exponent = out_.code_.size();
    unaryRule();
    auto& code = out_.code_;
    if (isConst(exponent)) {
      double e = code[exponent].value;
      if (e == std::floor(e) && std::abs(e) <= 64) {  // x^n by multiplication
        code.pop_back();
        --depth_;
        if (isConst(base)) code[base].value = powInt(code[base].value, int(e));
        else code.push_back({Op::PowInt, e});
        return;
      }
    }
    binary(Op::Pow, base, exponent);
  }

  void primary() {
    if (tok_.kind == Kind::Number) {
      emit(Op::Const, tok_.number);
      next();
      return;
    }
    if (symbol('(')) {
      int column = tok_.column;
      next();
      expression();
      if (!symbol(')'))
        fail(tok_.column,
             "expected ')' to close the '(' at column " + std::to_string(column) + ", found " + found());
      next();
      return;
    }
    if (tok_.kind == Kind::Name) {
      const std::string name = tok_.text;
      int column = tok_.column;
      if (name == "x" || name == "y" || name == "z") {
        emit(name == "x" ? Op::X : name == "y" ? Op::Y : Op::Z);
        next();
        return;
      }
      struct Fn { const char* name; Op op; int arity; };
      static const Fn kFunctions[] = {{"sqrt", Op::Sqrt, 1}, {"abs", Op::Abs, 1}, {"sin", Op::Sin, 1},
                                      {"cos", Op::Cos, 1},   {"exp", Op::Exp, 1}, {"min", Op::Min, 2},
                                      {"max", Op::Max, 2}};
      const Fn* fn = nullptr;
      for (const Fn& f : kFunctions)
        if (name == f.name) fn = &f;
      if (!fn)
        fail(column, "unknown name '" + name + "' (known: x, y, z, sqrt, abs, sin, cos, exp, min, max)");
      next();
      if (!symbol('(')) fail(tok_.column, "expected '(' after '" + name + "', found " + found());
      next();
      std::vector<size_t> starts;
      for (;;) {
        starts.push_back(out_.code_.size());
        expression();
        if (!symbol(',')) break;
        next();
      }
      if (!symbol(')'))
        fail(tok_.column, "expected ',' or ')' in the arguments of '" + name + "', found " + found());
      if (int(starts.size()) != fn->arity)
        fail(column, "'" + name + "' takes " + std::to_string(fn->arity) + " argument" +
                         (fn->arity > 1 ? "s" : "") +
                         ", got " + std::to_string(starts.size()));
      next();
      if (fn->arity == 1) unary(fn->op, starts[0]);
      else binary(fn->op, starts[0], starts[1]);
      return;
    }
    fail(tok_.column, "expected a number, x, y, z, a function or '(', found " + found());
  }

  const std::string& s_;
  size_t pos_ = 0;
  Token tok_;
  Expression out_;
  int depth_ = 0, maxDepth_ = 0, nesting_ = 0;
};

Expression Expression::parse(const std::string& text) { return Parser(text).parse(); }

}  // namespace lancer::implicit
