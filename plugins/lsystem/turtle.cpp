#include "plugins/lsystem/turtle.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <unordered_map>

#include "core/error.h"
#include "plugins/lsystem/text.h"

namespace lancer::lsystem {
namespace {

struct State {
  Vec3d p{0, 0, 0}, h{0, 1, 0}, l{-1, 0, 0}, u{0, 0, 1};
  double width = 0, step = 0;
  uint32_t color = 0;
  int64_t lastBranch = -1;  // the branch whose end is p, on this axis (tapering)
};

// Rotates the pair (x, y = axis x x) about the axis by `degrees`, right-handed.
void rotatePair(Vec3d& x, Vec3d& y, double degrees) {
  double c = std::cos(degrees * kRadians), s = std::sin(degrees * kRadians);
  Vec3d nx = x * c + y * s, ny = y * c - x * s;
  x = nx;
  y = ny;
}

// About L: the pair (H, L x H = -U).
void pitch(State& s, double degrees) {
  Vec3d minusU = -s.u;
  rotatePair(s.h, minusU, degrees);
  s.u = -minusU;
}

// The frame of the state as a transform of the piece space, where the turtle starts at
// the origin with H = +y, L = -x, U = +z: the columns are -L, H, U and the translation p.
Transform frameOf(const State& s) {
  return Transform(
      {-s.l.x, s.h.x, s.u.x, s.p.x, -s.l.y, s.h.y, s.u.y, s.p.y, -s.l.z, s.h.z, s.u.z, s.p.z, 0, 0, 0, 1});
}

uint64_t moduleHash(const Word& w, const Module& m) {
  uint64_t h = hashStep(uint64_t(static_cast<unsigned char>(m.symbol)) | uint64_t(m.parameterCount) << 8);
  for (int k = 0; k < m.parameterCount; ++k) {
    uint64_t bits;
    double v = w.parametersOf(m)[k];
    std::memcpy(&bits, &v, sizeof bits);
    h = hashStep(h ^ bits);
  }
  return h;
}

bool sameModules(const Word& w, size_t a, size_t b, size_t n) {
  for (size_t k = 0; k < n; ++k) {
    const Module &x = w.modules[a + k], &y = w.modules[b + k];
    if (x.symbol != y.symbol || x.parameterCount != y.parameterCount) return false;
    // (memcmp of no bytes still wants real pointers: a word without parameters has none.)
    if (x.parameterCount &&
        std::memcmp(w.parametersOf(x), w.parametersOf(y), sizeof(double) * x.parameterCount) != 0)
      return false;
  }
  return true;
}

std::string at(size_t i) {
  return " (module " + std::to_string(i + 1) + ")";
}

class Interpreter {
 public:
  Interpreter(const Word& word, const TurtleSettings& settings) : w_(word), settings_(settings) { index(); }

  PlantGeometry run(TurtleStats* stats) {
    State start;
    start.width = settings_.width;
    start.step = settings_.step;
    draw(0, w_.size(), 0, start, settings_.instancing);
    if (stats) *stats = stats_;
    return std::move(out_);
  }

 private:
  // Brackets matched, and, with instancing, what it needs of each branch: its hash, and
  // whether it may become a piece (long enough, no '$', its leaves closed inside it).
  void index() {
    size_t n = w_.size();
    match_.assign(n, 0);
    std::vector<size_t> stack;
    for (size_t i = 0; i < n; ++i) {
      char c = w_.modules[i].symbol;
      if (c == '[') stack.push_back(i);
      if (c == ']') {
        if (stack.empty()) throw Error("']' without '['" + at(i));
        match_[stack.back()] = i;
        stack.pop_back();
      }
    }
    if (!stack.empty()) throw Error("'[' is never closed" + at(stack.back()));
    if (!settings_.instancing) return;
    prefix_.assign(n + 1, 0);
    power_.assign(n + 1, 1);
    std::vector<uint32_t> dollars(n + 1, 0), opens(n + 1, 0), closes(n + 1, 0);
    for (size_t i = 0; i < n; ++i) {
      const Module& m = w_.modules[i];
      prefix_[i + 1] = prefix_[i] * kBase + moduleHash(w_, m);
      power_[i + 1] = power_[i] * kBase;
      dollars[i + 1] = dollars[i] + (m.symbol == '$');
      opens[i + 1] = opens[i] + (m.symbol == '{');
      closes[i + 1] = closes[i] + (m.symbol == '}');
    }
    for (size_t i = 0; i < n; ++i) {
      if (w_.modules[i].symbol != '[') continue;
      size_t j = match_[i] + 1, len = j - i;
      if (len < settings_.minModules || dollars[j] != dollars[i] ||
          opens[j] - opens[i] != closes[j] - closes[i])
        continue;
      ++occurrences_[rangeHash(i, j) ^ hashStep(len)];
    }
  }
  uint64_t rangeHash(size_t i, size_t j) const { return prefix_[j] - prefix_[i] * power_[j - i]; }

  // Draws w_[begin, end) into piece pieceIndex from state s.
  void draw(size_t begin, size_t end, uint32_t pieceIndex, State s, bool instancing) {
    // By index: building a repeated branch's piece may grow out_.pieces.
    auto piece = [&]() -> PlantPiece& { return out_.pieces[pieceIndex]; };
    std::vector<State> stack;
    std::vector<std::vector<Vec3d>> leaves;
    for (size_t i = begin; i < end; ++i) {
      const Module& m = w_.modules[i];
      const double* a = w_.parametersOf(m);
      double angle = m.parameterCount ? a[0] : settings_.angle;
      if (m.parameterCount && !std::isfinite(a[0]))
        throw Error(quotedToken(std::string(1, m.symbol)) + " has the non-finite parameter " +
                    formatNumber(a[0]) + at(i));
      switch (m.symbol) {
        case 'F':
        case 'f': {
          Vec3d next = s.p + s.h * (m.parameterCount ? a[0] : s.step);
          // Embree takes floats: a plant must stay where they are finite, with room to spare.
          if (!(std::abs(next.x) < 1e30 && std::abs(next.y) < 1e30 && std::abs(next.z) < 1e30))
            throw Error("the turtle leaves the range of floats" + at(i));
          if (!leaves.empty()) {
            leaves.back().push_back(next);
            s.lastBranch = -1;
          } else if (m.symbol == 'F' && Vec3f(next) == Vec3f(s.p)) {
            // A move too short for floats draws nothing: a branch needs a length (its axis
            // is its frame).
          } else if (m.symbol == 'F') {
            float r = float(0.5 * s.width);
            if (s.lastBranch >= 0) piece().branchPoints[2 * size_t(s.lastBranch) + 1].radius = r;
            piece().addBranch(Vec3f(s.p), r, Vec3f(next), r, s.color);
            s.lastBranch = int64_t(piece().branchCount() - 1);
          } else {
            s.lastBranch = -1;
          }
          s.p = next;
          break;
        }
        case '+':
        case '-':
          rotatePair(s.h, s.l, m.symbol == '+' ? angle : -angle);
          break;
        case '&':
        case '^':
          pitch(s, m.symbol == '&' ? angle : -angle);
          break;
        case '\\':
        case '/':
          rotatePair(s.l, s.u, m.symbol == '\\' ? angle : -angle);
          break;
        case '|':
          rotatePair(s.h, s.l, 180);
          break;
        case '$': {
          Vec3d side = cross(Vec3d(0, 1, 0), s.h);
          double len = length(side);
          if (len > 1e-9) {
            s.l = side / len;
            s.u = cross(s.h, s.l);
          }
          break;
        }
        case '!':
          s.width = m.parameterCount ? a[0] : s.width * settings_.widthDecay;
          if (!(s.width >= 0 && s.width < 1e30))
            throw Error("a width must be at least 0, got " + formatNumber(s.width) + at(i));
          break;
        case '"':
          s.step = m.parameterCount ? a[0] : s.step * settings_.stepDecay;
          if (!(std::abs(s.step) < 1e30)) throw Error("the step leaves the range of floats" + at(i));
          break;
        case '\'':
          ++s.color;
          break;
        case '{':
          leaves.push_back({s.p});
          break;
        case '.':
          if (!leaves.empty()) leaves.back().push_back(s.p);
          break;
        case '}': {
          if (leaves.empty()) throw Error("'}' without '{'" + at(i));
          addLeaf(piece(), leaves.back(), s.color);
          leaves.pop_back();
          break;
        }
        case '[': {
          if (instancing && leaves.empty() && tryInstance(i, s)) {
            i = match_[i];
            break;
          }
          stack.push_back(s);
          s.lastBranch = -1;  // a lateral branch starts an axis of its own: it tapers nothing
          break;
        }
        case ']':
          if (stack.empty()) throw Error("']' without '['" + at(i));
          s = stack.back();
          stack.pop_back();
          break;
        default:
          break;
      }
    }
    if (!leaves.empty()) throw Error("'{' is never closed (a leaf needs its '}')");
  }

  // The branch [...] at i as a part of a piece built once; false when it does not repeat.
  bool tryInstance(size_t i, const State& s) {
    size_t j = match_[i] + 1, len = j - i;
    if (len < settings_.minModules) return false;
    uint64_t h = rangeHash(i, j) ^ hashStep(len);
    auto count = occurrences_.find(h);
    if (count == occurrences_.end() || count->second < 2) return false;
    uint64_t widthBits, stepBits;
    std::memcpy(&widthBits, &s.width, 8);
    std::memcpy(&stepBits, &s.step, 8);
    uint64_t key = hashStep(hashStep(h ^ widthBits) ^ stepBits);
    auto found = pieces_.find(key);
    uint32_t piece;
    if (found == pieces_.end()) {
      piece = uint32_t(out_.pieces.size());
      out_.pieces.emplace_back();
      State local;
      local.width = s.width;
      local.step = s.step;
      draw(i, j, piece, local, false);
      // A small piece costs more in traversal (a ray that reaches a part starts a traversal
      // of its own) than it saves in memory: drawn in place, here and at every occurrence.
      const PlantPiece& built = out_.pieces.back();
      if (built.branchCount() + built.leafCount() < settings_.minPrimitives) {
        out_.pieces.pop_back();
        pieces_[key] = {kTooSmall, i};
        return false;
      }
      pieces_[key] = {piece, i};
    } else if (found->second.piece == kTooSmall) {
      return false;
    } else {
      // A hash collision would place the wrong branch: compare the modules.
      if (!sameModules(w_, found->second.source, i, len)) return false;
      piece = found->second.piece;
    }
    out_.parts.push_back({piece, frameOf(s), s.color});
    ++stats_.instancedBranches;
    return true;
  }

  void addLeaf(PlantPiece& piece, const std::vector<Vec3d>& polygon, uint32_t color) {
    // A fan from the first vertex, without its degenerate triangles (a leaf's outline
    // often returns to where it started).
    double scale = 0;
    for (const Vec3d& v : polygon) scale = std::max(scale, length(v - polygon[0]));
    for (size_t k = 1; k + 1 < polygon.size(); ++k) {
      Vec3d n = cross(polygon[k] - polygon[0], polygon[k + 1] - polygon[0]);
      if (!(length(n) > 1e-9 * scale * scale)) continue;
      uint32_t base = uint32_t(piece.leafPositions.size());
      for (const Vec3d* v : {&polygon[0], &polygon[k], &polygon[k + 1]})
        piece.leafPositions.push_back(Vec3f(*v));
      piece.leafIndices.insert(piece.leafIndices.end(), {base, base + 1, base + 2});
      piece.leafColor.push_back(color);
    }
  }

  static constexpr uint64_t kBase = 0x100000001b3ull;
  static constexpr uint32_t kTooSmall = ~0u;
  const Word& w_;
  const TurtleSettings& settings_;
  PlantGeometry out_;
  TurtleStats stats_;
  std::vector<size_t> match_;
  std::vector<uint64_t> prefix_, power_;
  std::unordered_map<uint64_t, uint32_t> occurrences_;
  struct PieceSource {
    uint32_t piece;
    size_t source;
  };
  std::unordered_map<uint64_t, PieceSource> pieces_;
};

}  // namespace

PlantGeometry interpretWord(const Word& word, const TurtleSettings& settings, TurtleStats* stats) {
  return Interpreter(word, settings).run(stats);
}

}  // namespace lancer::lsystem
