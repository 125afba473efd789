// Super-twisting observer, one channel (SPEC §3):
//   e = q - q_hat
//   dq_hat = v_hat + lambda |e|^(1/2) sign(e)
//   dv_hat = f(q, v_hat, u) + alpha sign(e)
//   tau dd_hat = alpha sign(e) - d_hat
// The last row low-pass filters the equivalent output injection alpha sign(e),
// whose average is the matched disturbance; its output is the estimate d_hat.
#pragma once

#include <cmath>

namespace quadsim {

/// sign with sign(0) = 0 (SPEC §3, §5.1).
inline double sign_of(double value) {
  return value == 0.0 ? 0.0 : std::copysign(1.0, value);
}

struct ObserverGains {
  double lambda = 0.0;  // the paper's Gamma
  double alpha = 0.0;   // the paper's B
  double inverse_tau = 0.0;  // 1 / filter_tau [1/s]
};

struct ObserverRates {
  double position_estimate = 0.0;      // dq_hat
  double velocity_estimate = 0.0;      // dv_hat
  double disturbance_estimate = 0.0;   // dd_hat
};

/// `nominal_acceleration` is f(q, v_hat, u) for this channel.
inline ObserverRates super_twisting_rates(const ObserverGains& gains, double measured,
                                          double position_estimate, double velocity_estimate,
                                          double disturbance_estimate,
                                          double nominal_acceleration) {
  const double e = measured - position_estimate;
  const double s = sign_of(e);
  const double injection = gains.alpha * s;
  return {velocity_estimate + gains.lambda * std::sqrt(std::abs(e)) * s,
          nominal_acceleration + injection,
          (injection - disturbance_estimate) * gains.inverse_tau};
}

}  // namespace quadsim
