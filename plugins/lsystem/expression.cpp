#include "plugins/lsystem/expression.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "plugins/lsystem/text.h"

namespace lancer::lsystem {

class ExpressionParser {
 public:
  ExpressionParser(const std::string& text, size_t begin, size_t end, const std::vector<std::string>& formals,
                   const std::map<std::string, double>& constants)
      : s_(text), pos_(begin), end_(end), formals_(formals), constants_(constants) {}

  Expression run() {
    parseOr();
    skip();
    if (pos_ != end_) fail("unexpected " + quotedToken(std::string(1, s_[pos_])));
    Expression e;
    e.code_ = std::move(code_);
    e.maxStack_ = maxDepth_;
    fold(e);
    return e;
  }

 private:
  using Op = Expression::Op;

  [[noreturn]] void fail(const std::string& message) const { throw SyntaxError{pos_, message}; }
  void skip() {
    while (pos_ < end_ && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool accept(const char* token) {
    skip();
    size_t n = std::char_traits<char>::length(token);
    if (pos_ + n > end_ || s_.compare(pos_, n, token) != 0) return false;
    // '<' must not take the '<' of '<=', nor '!' the '!' of '!='.
    if (n == 1 && pos_ + 1 < end_ && s_[pos_ + 1] == '=' &&
        (token[0] == '<' || token[0] == '>' || token[0] == '!'))
      return false;
    pos_ += n;
    return true;
  }
  void emit(Op op, double value = 0) {
    code_.push_back({op, value});
    bool pushes = op == Op::Const || op == Op::Arg;
    bool unary = op == Op::Neg || op == Op::Not || (op >= Op::Sin && op <= Op::Floor);
    depth_ += pushes ? 1 : unary ? 0 : -1;
    if (depth_ > maxDepth_) maxDepth_ = depth_;
  }

  void parseOr() {
    parseAnd();
    while (accept("||")) parseAnd(), emit(Op::Or);
  }
  void parseAnd() {
    parseCompare();
    while (accept("&&")) parseCompare(), emit(Op::And);
  }
  void parseCompare() {
    parseSum();
    static const std::pair<const char*, Op> ops[] = {{"<=", Op::Le}, {">=", Op::Ge}, {"==", Op::Eq},
                                                     {"!=", Op::Ne}, {"<", Op::Lt},  {">", Op::Gt}};
    for (const auto& [token, op] : ops)
      if (accept(token)) {
        parseSum();
        emit(op);
        return;
      }
  }
  void parseSum() {
    parseProduct();
    for (;;) {
      if (accept("+"))
        parseProduct(), emit(Op::Add);
      else if (accept("-"))
        parseProduct(), emit(Op::Sub);
      else
        return;
    }
  }
  void parseProduct() {
    parseUnary();
    for (;;) {
      if (accept("*"))
        parseUnary(), emit(Op::Mul);
      else if (accept("/"))
        parseUnary(), emit(Op::Div);
      else
        return;
    }
  }
  void parseUnary() {
    if (++nesting_ > 200) fail("expression nested too deeply");
    if (accept("-"))
      parseUnary(), emit(Op::Neg);
    else if (accept("+"))
      parseUnary();
    else if (accept("!"))
      parseUnary(), emit(Op::Not);
    else {
      parsePrimary();
      if (accept("^")) parseUnary(), emit(Op::Pow);
    }
    --nesting_;
  }
  void parsePrimary() {
    skip();
    if (pos_ >= end_) fail("expected a number, a name or '('");
    char c = s_[pos_];
    if (accept("(")) {
      parseOr();
      if (!accept(")")) fail("expected ')'");
      return;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* start = s_.c_str() + pos_;
      char* stop = nullptr;
      double v = std::strtod(start, &stop);
      if (stop == start || !std::isfinite(v)) fail("malformed number");
      pos_ += size_t(stop - start);
      if (pos_ > end_) fail("malformed number");
      emit(Op::Const, v);
      return;
    }
    if (!std::isalpha(static_cast<unsigned char>(c)) && c != '_') fail("expected a number, a name or '('");
    size_t start = pos_;
    while (pos_ < end_ && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_')) ++pos_;
    std::string name = s_.substr(start, pos_ - start);
    skip();
    if (pos_ < end_ && s_[pos_] == '(') {
      static const std::pair<const char*, Op> functions[] = {
          {"sin", Op::Sin}, {"cos", Op::Cos}, {"tan", Op::Tan},     {"sqrt", Op::Sqrt}, {"abs", Op::Abs},
          {"exp", Op::Exp}, {"log", Op::Log}, {"floor", Op::Floor}, {"min", Op::Min},   {"max", Op::Max}};
      for (const auto& [fname, op] : functions) {
        if (name != fname) continue;
        ++pos_;
        parseOr();
        if (op == Op::Min || op == Op::Max) {
          if (!accept(",")) fail("'" + name + "' takes two arguments");
          parseOr();
        }
        if (!accept(")")) fail("expected ')' after the argument of '" + name + "'");
        emit(op);
        return;
      }
      pos_ = start;
      fail("unknown function '" + name + "'");
    }
    for (size_t i = 0; i < formals_.size(); ++i)
      if (formals_[i] == name) return emit(Op::Arg, double(i));
    auto k = constants_.find(name);
    if (k != constants_.end()) return emit(Op::Const, k->second);
    pos_ = start;
    fail("unknown name '" + name + "' (not a parameter of the predecessor nor a constant)");
  }

  // A program without parameters is one constant.
  static void fold(Expression& e) {
    for (const auto& i : e.code_)
      if (i.op == Op::Arg) return;
    if (e.code_.size() == 1) return;
    double v = e.evaluate(nullptr);
    e.code_ = {{Op::Const, v}};
    e.maxStack_ = 1;
  }

  const std::string& s_;
  size_t pos_, end_;
  const std::vector<std::string>& formals_;
  const std::map<std::string, double>& constants_;
  std::vector<Expression::Instr> code_;
  int depth_ = 0, maxDepth_ = 0, nesting_ = 0;
};

Expression Expression::parse(const std::string& text, size_t begin, size_t end,
                             const std::vector<std::string>& formals,
                             const std::map<std::string, double>& constants) {
  return ExpressionParser(text, begin, end, formals, constants).run();
}

double Expression::evaluate(const double* actuals) const {
  double small[32];
  std::vector<double> big;
  double* stack = small;
  if (maxStack_ > 32) big.resize(size_t(maxStack_)), stack = big.data();
  int top = -1;
  for (const Instr& i : code_) {
    double& a = stack[top > 0 ? top - 1 : 0];
    double b = top >= 0 ? stack[top] : 0;
    switch (i.op) {
      case Op::Const:
        stack[++top] = i.value;
        continue;
      case Op::Arg:
        stack[++top] = actuals[size_t(i.value)];
        continue;
      case Op::Neg:
        stack[top] = -b;
        continue;
      case Op::Not:
        stack[top] = b == 0;
        continue;
      case Op::Sin:
        stack[top] = std::sin(b * kRadians);
        continue;
      case Op::Cos:
        stack[top] = std::cos(b * kRadians);
        continue;
      case Op::Tan:
        stack[top] = std::tan(b * kRadians);
        continue;
      case Op::Sqrt:
        stack[top] = std::sqrt(b);
        continue;
      case Op::Abs:
        stack[top] = std::abs(b);
        continue;
      case Op::Exp:
        stack[top] = std::exp(b);
        continue;
      case Op::Log:
        stack[top] = std::log(b);
        continue;
      case Op::Floor:
        stack[top] = std::floor(b);
        continue;
      case Op::Add:
        a = a + b;
        break;
      case Op::Sub:
        a = a - b;
        break;
      case Op::Mul:
        a = a * b;
        break;
      case Op::Div:
        a = a / b;
        break;
      case Op::Pow:
        a = std::pow(a, b);
        break;
      case Op::Lt:
        a = a < b;
        break;
      case Op::Le:
        a = a <= b;
        break;
      case Op::Gt:
        a = a > b;
        break;
      case Op::Ge:
        a = a >= b;
        break;
      case Op::Eq:
        a = a == b;
        break;
      case Op::Ne:
        a = a != b;
        break;
      case Op::And:
        a = (a != 0) && (b != 0);
        break;
      case Op::Or:
        a = (a != 0) || (b != 0);
        break;
      case Op::Min:
        a = std::min(a, b);
        break;
      case Op::Max:
        a = std::max(a, b);
        break;
    }
    --top;
  }
  return top >= 0 ? stack[top] : 0;
}

}  // namespace lancer::lsystem
