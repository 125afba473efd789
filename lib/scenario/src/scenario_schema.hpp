// The scenario's YAML schema (SPEC §10), written once: Reader (scenario_yaml.cpp)
// walks a YAML tree through it into a Scenario, Writer (scenario_writer.cpp) walks
// a Scenario through it into YAML text, and the keys each map declares here are
// the only valid keys. Archive is Reader or Writer; S is Scenario or const
// Scenario, Sig is Signal or const Signal, Term a SpectrumTerm. Internal to
// quadsim_scenario.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "quadsim/core/scenario.hpp"

namespace quadsim::io::detail {

enum class Presence { optional, required };

/// The keys that depend on a spectrum's shape, beside the common ones (SPEC §12.2).
constexpr std::array<std::string_view, 5> kSpectrumShapeKeys = {"level", "rms", "length",
                                                                "airspeed", "points"};

template <class Archive, class Term>
void describe_spectrum_term(Archive& archive, Term& term) {  // SPEC §12.2
  archive.choice("shape", term.shape, kSpectrumShapeNames, Presence::required);
  archive.fixed_list("band", term.band, Presence::required);
  archive.scalar("components", term.components);
  archive.scalar("gain", term.gain);
  const std::string_view shape = name_of(kSpectrumShapeNames, term.shape);
  archive.keys_of_choice("shape", shape, kSpectrumShapeKeys, [&] {
    switch (term.shape) {
      case SpectrumShape::flat:
        archive.exactly_one_of("level", term.level, "rms", term.rms, term.flat_by_rms);
        break;
      case SpectrumShape::dryden_u:
      case SpectrumShape::dryden_v:
      case SpectrumShape::dryden_w:
        archive.scalar("rms", term.rms, Presence::required);
        archive.scalar("length", term.length, Presence::required);
        archive.scalar("airspeed", term.airspeed, Presence::required);
        break;
      case SpectrumShape::table:
        archive.point_list("points", term.points, Presence::required);
        break;
    }
  });
}

template <class Archive, class Sig>
void describe_signal(Archive& archive, Sig& signal) {  // SPEC §4, §12.2
  archive.scalar("offset", signal.offset);
  archive.scalar("slope", signal.slope);
  archive.list("sines", signal.sines, [&archive](auto& sine) {
    archive.scalar("amplitude", sine.amplitude);
    archive.angular_frequency("omega", "frequency", sine.omega);
    archive.scalar("phase", sine.phase);
  });
  // Written only when non-empty: a scenario without them resolves as before.
  archive.list_if_any("steps", signal.steps, [&archive](auto& step) {
    archive.scalar("time", step.time);
    archive.scalar("value", step.value);
  });
  archive.list_if_any("gusts", signal.gusts, [&archive](auto& gust) {
    archive.scalar("start", gust.start);
    archive.scalar("length", gust.length);
    archive.scalar("amplitude", gust.amplitude);
  });
  archive.list_if_any("spectrum", signal.spectra,
                      [&archive](auto& term) { describe_spectrum_term(archive, term); });
}

template <class Archive, class S>
void describe_scenario(Archive& archive, S& s) {
  archive.scalar("name", s.name, Presence::required);
  archive.scalar("description", s.description);
  archive.scalar("seed", s.seed);  // SPEC §12.1
  archive.section("simulation", [&] {
    archive.scalar("duration", s.simulation.duration);
    archive.scalar("dt", s.simulation.dt);
    archive.choice("integrator", s.simulation.integrator, kIntegratorNames);
  });
  archive.section("vehicle", [&] {
    archive.scalar("mass", s.vehicle.mass);
    archive.scalar("gravity", s.vehicle.gravity);
    archive.fixed_list("inertia", s.vehicle.inertia);
    archive.scalar("arm_length", s.vehicle.arm_length);
    archive.choice("coupling", s.vehicle.coupling, kCouplingNames);
    archive.choice("horizontal", s.vehicle.horizontal, kHorizontalNames);
  });
  // q_i(0) by channel name, v_i(0) as d<name>, in the layout of types.hpp.
  archive.section("initial_state", [&] {
    for (std::size_t i = 0; i < kChannels; ++i) {
      archive.scalar(kChannelNames[i], s.initial_state[position_index(i)]);
    }
    for (std::size_t i = 0; i < kChannels; ++i) {
      archive.scalar(fmt::format("d{}", kChannelNames[i]), s.initial_state[velocity_index(i)]);
    }
  });
  archive.signals_by_channel("reference", s.reference, std::nullopt);
  archive.signals_by_channel("disturbance", s.disturbance, "all");
  archive.section("controller", [&] {
    archive.per_channel("lambda", s.controller.lambda);
    archive.per_channel("k1", s.controller.k1);
    archive.per_channel("k2", s.controller.k2);
    archive.choice("switching", s.controller.switching, kSwitchingNames);
    archive.scalar("boundary_layer", s.controller.boundary_layer);
    archive.scalar("compensation", s.controller.compensation);
    archive.choice("feedback", s.controller.feedback, kFeedbackNames);
    archive.scalar("max_tilt", s.controller.max_tilt);                          // SPEC §5.4
    archive.scalar("command_filter_omega", s.controller.command_filter_omega);  // SPEC §13.1
    archive.scalar("sample_time", s.controller.sample_time);                    // SPEC §13.3
    archive.optional_section("model", [&] {                                     // SPEC §13.4
      archive.optional_scalar("mass", s.controller.model.mass);
      archive.optional_fixed_list("inertia", s.controller.model.inertia);
      archive.optional_scalar("arm_length", s.controller.model.arm_length);
      archive.optional_scalar("gravity", s.controller.model.gravity);
    });
  });
  archive.section("observer", [&] {
    archive.per_channel("lambda", s.observer.lambda);
    archive.per_channel("alpha", s.observer.alpha);
    archive.scalar("filter_tau", s.observer.filter_tau);
    archive.choice("initial", s.observer.initial, kObserverInitialNames);
    archive.choice("kind", s.observer.kind, kObserverKindNames);  // SPEC §13.5
    archive.per_channel("bandwidth", s.observer.bandwidth);
  });
  archive.section("sensors", [&] {  // SPEC §12.3
    archive.per_channel("noise", s.sensors.noise);
    archive.per_channel("bias", s.sensors.bias);
    archive.per_channel("quantization", s.sensors.quantization);
  });
  archive.section("actuators", [&] {  // SPEC §13.2
    archive.choice("model", s.actuators.model, kActuatorModelNames);
    archive.choice("geometry", s.actuators.geometry, kRotorGeometryNames);
    archive.scalar("thrust_coefficient", s.actuators.thrust_coefficient);
    archive.scalar("drag_coefficient", s.actuators.drag_coefficient);
    archive.scalar("min_speed", s.actuators.min_speed);
    archive.scalar("max_speed", s.actuators.max_speed);
    archive.scalar("time_constant", s.actuators.time_constant);
  });
  archive.section("output", [&] {
    archive.scalar("file", s.output.file);
    archive.scalar("every", s.output.every);
    archive.scalar("trajectory", s.output.trajectory);
  });
}

}  // namespace quadsim::io::detail
