// Conventions used throughout quadsim (SPEC §1), stated once:
//   - SI units: angles [rad], positions [m], time [s], angular frequency [rad/s].
//   - z points up; gravity acts along -z.
//   - Six channels, always in the order phi, theta, psi, x, y, z (index 0..5 here,
//     i = 1..6 in SPEC and the paper).
//   - Plant state (12): [phi, dphi, theta, dtheta, psi, dpsi, x, dx, y, dy, z, dz],
//     i.e. q_i at 2i and v_i at 2i+1 (0-based).
//   - Inputs (6): U1 thrust, U2..U4 torques, ux, uy horizontal virtual inputs.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace quadsim {

inline constexpr std::size_t kChannels = 6;
inline constexpr std::size_t kPlantStates = 2 * kChannels;
inline constexpr std::size_t kInputs = 6;

enum class Channel : std::size_t { phi = 0, theta, psi, x, y, z };

inline constexpr std::array<std::string_view, kChannels> kChannelNames = {
    "phi", "theta", "psi", "x", "y", "z"};
inline constexpr std::array<std::string_view, kInputs> kInputNames = {
    "U1", "U2", "U3", "U4", "ux", "uy"};

/// One value per channel, in channel order; T is double or a lane type (simd.hpp).
template <class T>
using PerChannelOf = std::array<T, kChannels>;
using PerChannel = PerChannelOf<double>;
/// Plant state in the layout above.
using PlantState = std::array<double, kPlantStates>;
/// Inputs in the order U1, U2, U3, U4, ux, uy.
template <class T>
using InputsOf = std::array<T, kInputs>;
using Inputs = InputsOf<double>;

constexpr std::size_t position_index(std::size_t channel) { return 2 * channel; }
constexpr std::size_t velocity_index(std::size_t channel) { return 2 * channel + 1; }

inline constexpr std::size_t kU1 = 0;
inline constexpr std::size_t kU2 = 1;
inline constexpr std::size_t kU3 = 2;
inline constexpr std::size_t kU4 = 3;
inline constexpr std::size_t kUx = 4;
inline constexpr std::size_t kUy = 5;

constexpr PerChannel filled(double value) {
  return {value, value, value, value, value, value};
}

}  // namespace quadsim
