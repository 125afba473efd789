#include "quadsim/core/actuators.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace quadsim {

RotorSet::RotorSet(const ActuatorConfig& config)
    : thrust_coefficient_(config.thrust_coefficient),
      inverse_thrust_coefficient_(1.0 / config.thrust_coefficient),
      min_speed_sq_(config.min_speed * config.min_speed),
      max_speed_sq_(config.max_speed * config.max_speed),
      min_speed_sq_pair_{min_speed_sq_, min_speed_sq_},
      max_speed_sq_pair_{max_speed_sq_, max_speed_sq_},
      time_constant_(config.time_constant),
      inverse_time_constant_(config.time_constant > 0.0 ? 1.0 / config.time_constant : 0.0) {
  const double c = config.drag_coefficient / config.thrust_coefficient;
  const double h = 1.0 / std::sqrt(2.0);
  if (config.geometry == RotorGeometry::plus) {
    mixer_ = {{{1, 1, 1, 1}, {0, 1, 0, -1}, {-1, 0, 1, 0}, {c, -c, c, -c}}};
  } else {
    mixer_ = {{{1, 1, 1, 1}, {h, h, -h, -h}, {-h, h, h, -h}, {c, -c, c, -c}}};
  }
  Eigen::Matrix4d m;
  for (std::size_t r = 0; r < kRotors; ++r) {
    for (std::size_t col = 0; col < kRotors; ++col) {
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(col)) = mixer_[r][col];
    }
  }
  const Eigen::Matrix4d inverse = m.inverse();
  for (std::size_t r = 0; r < kRotors; ++r) {
    for (std::size_t col = 0; col < kRotors; ++col) {
      inverse_mixer_[r][col] =
          inverse(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(col));
    }
  }
  mixer_pairs_ = paired(mixer_);
  inverse_mixer_pairs_ = paired(inverse_mixer_);
}

RotorSet::PairedMatrix RotorSet::paired(const Matrix& matrix) {
  PairedMatrix out;
  for (std::size_t col = 0; col < kRotors; ++col) {
    out[col] = {simd::Double2{matrix[0][col], matrix[1][col]},
                simd::Double2{matrix[2][col], matrix[3][col]}};
  }
  return out;
}

}  // namespace quadsim
