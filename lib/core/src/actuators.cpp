#include "quadsim/core/actuators.hpp"

#include <Eigen/Dense>

#include <cmath>

namespace quadsim {

template <class T>
RotorSetOf<T>::RotorSetOf(const ActuatorConfig& config)
  requires simd::kScalar<T>
    : thrust_coefficient_(config.thrust_coefficient),
      inverse_thrust_coefficient_(1.0 / config.thrust_coefficient),
      min_speed_sq_(config.min_speed * config.min_speed),
      max_speed_sq_(config.max_speed * config.max_speed),
      min_speed_sq_pair_{min_speed_sq_, min_speed_sq_},
      max_speed_sq_pair_{max_speed_sq_, max_speed_sq_},
      inverse_time_constant_(config.time_constant > 0.0 ? 1.0 / config.time_constant : 0.0) {
  const double c = config.drag_coefficient / config.thrust_coefficient;
  const double h = 1.0 / std::sqrt(2.0);
  Eigen::Matrix4d mixer;  // M (SPEC §13.2)
  if (config.geometry == RotorGeometry::plus) {
    mixer << 1, 1, 1, 1, 0, 1, 0, -1, -1, 0, 1, 0, c, -c, c, -c;
  } else {
    mixer << 1, 1, 1, 1, h, h, -h, -h, -h, h, h, -h, c, -c, c, -c;
  }
  // Each column as its rows 0-1 and 2-3, the form multiply() takes.
  const auto paired = [](const Eigen::Matrix4d& matrix) {
    PairedMatrix out;
    for (Eigen::Index col = 0; col < 4; ++col) {
      out[static_cast<std::size_t>(col)] = {simd::Double2{matrix(0, col), matrix(1, col)},
                                            simd::Double2{matrix(2, col), matrix(3, col)}};
    }
    return out;
  };
  mixer_ = paired(mixer);
  inverse_mixer_ = paired(mixer.inverse());
}

template RotorSetOf<double>::RotorSetOf(const ActuatorConfig&);

}  // namespace quadsim
