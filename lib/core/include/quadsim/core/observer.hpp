// The observers, one channel each: the super-twisting observer of SPEC §3
// (default), the linear extended-state observer of SPEC §13.5, and the
// forward-Euler sample step of each for a sampled controller (SPEC §13.3).
//
// Super-twisting observer (SPEC §3):
//   e = q - q_hat
//   dq_hat = v_hat + lambda |e|^(1/2) sign(e)
//   dv_hat = f(q, v_hat, u) + alpha sign(e)
//   tau dd_hat = alpha sign(e) - d_hat
// The last row low-pass filters the equivalent output injection alpha sign(e),
// whose average is the matched disturbance; its output is the estimate d_hat.
#pragma once

#include <cmath>

#include "quadsim/core/simd.hpp"

namespace quadsim {

/// sign with sign(0) = 0 (SPEC §3, §5.1), lane by lane.
template <class T>
[[gnu::always_inline]] inline T sign_of(T value) {
  if constexpr (simd::kScalar<T>) {
    return value == 0.0 ? 0.0 : std::copysign(1.0, value);
  } else {
    return simd::select<T>(value == 0.0, T{}, simd::copysign_of(simd::broadcast<T>(1.0), value));
  }
}

template <class T>
struct ObserverGainsOf {
  T lambda{};  // the paper's Gamma
  T alpha{};   // the paper's B
  T inverse_tau{};  // 1 / filter_tau [1/s]
};
using ObserverGains = ObserverGainsOf<double>;

template <class T>
struct ObserverRatesOf {
  T position_estimate{};      // dq_hat
  T velocity_estimate{};      // dv_hat
  T disturbance_estimate{};   // dd_hat
};
using ObserverRates = ObserverRatesOf<double>;

/// The output injections of e = q - q_hat: lambda |e|^(1/2) sign(e) into dq_hat
/// and alpha sign(e) into dv_hat and the filter.
template <class T>
struct InjectionsOf {
  T position{};
  T velocity{};
};

template <class T>
[[gnu::always_inline]] inline InjectionsOf<T> super_twisting_injections(
    const ObserverGainsOf<T>& gains, T measured, T position_estimate) {
  const T e = measured - position_estimate;
  const T s = sign_of(e);
  return {gains.lambda * simd::sqrt_of(simd::abs_of(e)) * s, gains.alpha * s};
}

/// `nominal_acceleration` is f(q, v_hat, u) for this channel.
template <class T>
[[gnu::always_inline]] inline ObserverRatesOf<T> super_twisting_rates(
    const ObserverGainsOf<T>& gains, T measured, T position_estimate, T velocity_estimate,
    T disturbance_estimate, T nominal_acceleration) {
  const InjectionsOf<T> injection = super_twisting_injections(gains, measured, position_estimate);
  return {velocity_estimate + injection.position, nominal_acceleration + injection.velocity,
          (injection.velocity - disturbance_estimate) * gains.inverse_tau};
}

/// One channel's estimates (q_hat, v_hat, d_hat).
template <class T>
struct ChannelEstimateOf {
  T position{};
  T velocity{};
  T disturbance{};
};
using ChannelEstimate = ChannelEstimateOf<double>;

/// STO forward-Euler step over Ts (SPEC §13.3), written as SPEC writes it:
///   q_hat += Ts (v_hat + lambda |e|^1/2 sign e)
///   v_hat += Ts (f + alpha sign e)
///   d_hat += (Ts / tau)(alpha sign e - d_hat)
/// The rates' injections; d_hat's row is not Ts times the rates' (injection -
/// d_hat) / tau, which rounds otherwise.
template <class T>
[[gnu::always_inline]] inline ChannelEstimateOf<T> super_twisting_sample_step(
    const ObserverGainsOf<T>& gains, T step_over_tau, double sample_time, T measured,
    const ChannelEstimateOf<T>& now, T nominal_acceleration) {
  const InjectionsOf<T> injection = super_twisting_injections(gains, measured, now.position);
  return {now.position + sample_time * (now.velocity + injection.position),
          now.velocity + sample_time * (nominal_acceleration + injection.velocity),
          now.disturbance + step_over_tau * (injection.velocity - now.disturbance)};
}

// Linear extended-state observer, bandwidth omega_o (SPEC §13.5):
//   e = y - q_hat;  dq_hat = v_hat + 3 w e;  dv_hat = f + d_hat + 3 w^2 e;  dd_hat = w^3 e
template <class T>
struct EsoGainsOf {
  T three_omega{};     // 3 w
  T three_omega_sq{};  // 3 w^2
  T omega_cubed{};     // w^3
  static EsoGainsOf from_bandwidth(double omega)
    requires simd::kScalar<T>
  {
    return {3.0 * omega, 3.0 * omega * omega, omega * omega * omega};
  }
};
using EsoGains = EsoGainsOf<double>;

template <class T>
[[gnu::always_inline]] inline ObserverRatesOf<T> extended_state_rates(
    const EsoGainsOf<T>& gains, T measured, T position_estimate, T velocity_estimate,
    T disturbance_estimate, T nominal_acceleration) {
  const T e = measured - position_estimate;
  return {velocity_estimate + gains.three_omega * e,
          nominal_acceleration + disturbance_estimate + gains.three_omega_sq * e,
          gains.omega_cubed * e};
}

/// ESO forward-Euler step over Ts (SPEC §13.3, §13.5).
template <class T>
[[gnu::always_inline]] inline ChannelEstimateOf<T> extended_state_sample_step(
    const EsoGainsOf<T>& gains, double sample_time, T measured, const ChannelEstimateOf<T>& now,
    T nominal_acceleration) {
  const ObserverRatesOf<T> rates = extended_state_rates<T>(
      gains, measured, now.position, now.velocity, now.disturbance, nominal_acceleration);
  return {now.position + sample_time * rates.position_estimate,
          now.velocity + sample_time * rates.velocity_estimate,
          now.disturbance + sample_time * rates.disturbance_estimate};
}

}  // namespace quadsim
