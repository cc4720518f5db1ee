// Piecewise-constant distributions in 1D and 2D: sampling by inverting the CDF, and the
// density of any point, so that a sampled value and an evaluated pdf always agree (MIS
// needs both). The 2D form is a marginal distribution over rows and a conditional one per
// row; the environment light samples its lat-long image with it.
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/math/vec.h"

namespace lancer {

class Distribution1D {
 public:
  Distribution1D() = default;
  // Weights must be non-negative and finite; an all-zero function becomes uniform, so that
  // the distribution is always valid (the caller decides whether to use it).
  explicit Distribution1D(const float* f, size_t n) : func_(f, f + n), cdf_(n + 1) {
    cdf_[0] = 0;
    for (size_t i = 0; i < n; ++i) cdf_[i + 1] = cdf_[i] + double(std::max(0.0f, f[i])) / double(n);
    integral_ = cdf_[n];
    if (integral_ <= 0) {
      for (size_t i = 0; i <= n; ++i) cdf_[i] = double(i) / double(n);
      std::fill(func_.begin(), func_.end(), 1.0f);
      uniform_ = true;
    } else {
      for (size_t i = 1; i <= n; ++i) cdf_[i] /= integral_;
    }
    cdf_[n] = 1;
  }

  size_t size() const { return func_.size(); }
  // The integral of f over [0, 1] (mean of the weights); 0 when all were zero.
  double integral() const { return uniform_ ? 0.0 : integral_; }

  // A continuous sample x in [0, 1) with its density pdf(x) = f(x) / integral, and the cell.
  float sampleContinuous(float u, float& pdf, size_t& index) const {
    size_t n = func_.size();
    // The last i with cdf[i] <= u.
    auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
    index = std::min(n - 1, size_t(std::max<ptrdiff_t>(0, (it - cdf_.begin()) - 1)));
    while (index + 1 < n && cdf_[index + 1] <= cdf_[index]) ++index;  // skip empty cells
    double width = cdf_[index + 1] - cdf_[index];
    double du = width > 0 ? (double(u) - cdf_[index]) / width : 0.5;
    pdf = float(pdfOf(index));
    float x = float((double(index) + std::clamp(du, 0.0, 1.0)) / double(n));
    return std::min(x, 0x1.fffffep-1f);
  }

  // The density of a continuous sample at cell index.
  double pdfOf(size_t index) const {
    double mean = uniform_ ? 1.0 : integral_;
    return double(uniform_ ? 1.0f : std::max(0.0f, func_[index])) / mean;
  }
  float pdf(float x) const {
    size_t n = func_.size();
    size_t i = std::min(n - 1, size_t(std::max(0.0f, x) * float(n)));
    return float(pdfOf(i));
  }

 private:
  std::vector<float> func_;
  std::vector<double> cdf_;
  double integral_ = 0;
  bool uniform_ = false;
};

// f(u, v) on [0,1]^2, given as nu x nv cells (row-major: v selects the row).
class Distribution2D {
 public:
  Distribution2D() = default;
  Distribution2D(const float* f, size_t nu, size_t nv) {
    conditional_.reserve(nv);
    std::vector<float> marginal(nv);
    for (size_t v = 0; v < nv; ++v) {
      conditional_.emplace_back(f + v * nu, nu);
      marginal[v] = float(conditional_.back().integral());
    }
    marginal_ = Distribution1D(marginal.data(), nv);
  }

  double integral() const { return marginal_.integral(); }

  Vec2f sample(Vec2f u, float& pdf) const {
    float pdfV, pdfU;
    size_t v, iu;
    float y = marginal_.sampleContinuous(u.y, pdfV, v);
    float x = conditional_[v].sampleContinuous(u.x, pdfU, iu);
    pdf = pdfU * pdfV;
    return {x, y};
  }

  float pdf(Vec2f p) const {
    size_t nv = conditional_.size();
    size_t v = std::min(nv - 1, size_t(std::max(0.0f, p.y) * float(nv)));
    return conditional_[v].pdf(p.x) * marginal_.pdf(p.y);
  }

 private:
  std::vector<Distribution1D> conditional_;
  Distribution1D marginal_;
};

}  // namespace lancer
