#pragma once
// An angle that advances by a constant amount every step, theta_k = theta_0 +
// k delta (the orbit's node and argument of latitude, the Sun's mean longitude
// and anomaly: docs/model.md sections 3 and 4 make each linear in time). Its cosine
// and sine come without per-step trigonometry: exact at every 64th step (the
// anchor), and from the angle-sum identity with a table of cos/sin(j delta)
// in between, so the error is a few ulp and does not accumulate with k
// (docs/performance.md, "History build").
#include <array>
#include <cmath>
#include <cstddef>

namespace stplace {

class PhaseStepper {
 public:
  static constexpr std::size_t kAnchorEvery = 64;

  PhaseStepper() = default;
  /// theta_0 and delta in rad.
  PhaseStepper(double theta0_rad, double delta_rad) : theta0_(theta0_rad), delta_(delta_rad) {
    for (std::size_t j = 0; j < kAnchorEvery; ++j) {
      cos_j_[j] = std::cos(static_cast<double>(j) * delta_rad);
      sin_j_[j] = std::sin(static_cast<double>(j) * delta_rad);
    }
  }

  /// cos and sin of theta_k; cheapest when k is visited in increasing order.
  void at(std::size_t k, double& c, double& s) {
    const std::size_t anchor = k - k % kAnchorEvery;
    if (anchor != anchor_) {
      anchor_ = anchor;
      const double theta = theta0_ + static_cast<double>(anchor) * delta_;
      anchor_cos_ = std::cos(theta);
      anchor_sin_ = std::sin(theta);
    }
    const std::size_t j = k - anchor;
    c = anchor_cos_ * cos_j_[j] - anchor_sin_ * sin_j_[j];
    s = anchor_sin_ * cos_j_[j] + anchor_cos_ * sin_j_[j];
  }

  /// cos and sin of theta_k for the kAnchorEvery steps k = anchor .. anchor + kAnchorEvery - 1
  /// (anchor a multiple of kAnchorEvery), into c and s: the values at() gives, bit for bit,
  /// in a loop the compiler can vectorise.
  void block(std::size_t anchor, double* c, double* s) const {
    const double theta = theta0_ + static_cast<double>(anchor) * delta_;
    const double ac = std::cos(theta), as = std::sin(theta);
    for (std::size_t j = 0; j < kAnchorEvery; ++j) {
      c[j] = ac * cos_j_[j] - as * sin_j_[j];
      s[j] = as * cos_j_[j] + ac * sin_j_[j];
    }
  }

  /// theta_k itself, rad (not reduced).
  double angle(std::size_t k) const { return theta0_ + static_cast<double>(k) * delta_; }

 private:
  double theta0_ = 0, delta_ = 0;
  std::array<double, kAnchorEvery> cos_j_{}, sin_j_{};
  std::size_t anchor_ = static_cast<std::size_t>(-1);
  double anchor_cos_ = 1, anchor_sin_ = 0;
};

}  // namespace stplace
