// Scenario YAML (SPEC §10): strict loading with located messages, per-channel
// and signal forms, --set overrides, and the YAML round trip.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "quadsim/core/scenario.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::io {
namespace {

constexpr std::string_view kSource = "case.yaml";

Scenario load(const std::string& yaml, const std::vector<Override>& overrides = {}) {
  return load_scenario_string(yaml, kSource, overrides);
}

/// The message of the ScenarioError that loading `yaml` throws ("" if none).
std::string load_error(const std::string& yaml, const std::vector<Override>& overrides = {}) {
  try {
    load(yaml, overrides);
  } catch (const ScenarioError& error) {
    return error.what();
  }
  return "";
}

#define EXPECT_LOAD_ERROR(yaml, overrides, expected) \
  EXPECT_PRED_FORMAT2(::testing::IsSubstring, expected, load_error(yaml, overrides))

void expect_same_signal(const Signal& a, const Signal& b, const std::string& where) {
  SCOPED_TRACE(where);
  EXPECT_EQ(a.offset, b.offset);
  EXPECT_EQ(a.slope, b.slope);
  ASSERT_EQ(a.sines.size(), b.sines.size());
  for (std::size_t k = 0; k < a.sines.size(); ++k) {
    EXPECT_EQ(a.sines[k].amplitude, b.sines[k].amplitude) << "sine " << k;
    EXPECT_EQ(a.sines[k].omega, b.sines[k].omega) << "sine " << k;
    EXPECT_EQ(a.sines[k].phase, b.sines[k].phase) << "sine " << k;
  }
}

/// Field-by-field equality, exact (the round trip must not lose a bit).
void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.simulation.duration, b.simulation.duration);
  EXPECT_EQ(a.simulation.dt, b.simulation.dt);
  EXPECT_EQ(a.simulation.integrator, b.simulation.integrator);
  EXPECT_EQ(a.vehicle.mass, b.vehicle.mass);
  EXPECT_EQ(a.vehicle.gravity, b.vehicle.gravity);
  EXPECT_EQ(a.vehicle.inertia, b.vehicle.inertia);
  EXPECT_EQ(a.vehicle.arm_length, b.vehicle.arm_length);
  EXPECT_EQ(a.vehicle.coupling, b.vehicle.coupling);
  EXPECT_EQ(a.vehicle.horizontal, b.vehicle.horizontal);
  EXPECT_EQ(a.initial_state, b.initial_state);
  for (std::size_t i = 0; i < kChannels; ++i) {
    const std::string channel(kChannelNames[i]);
    expect_same_signal(a.reference[i], b.reference[i], "reference." + channel);
    expect_same_signal(a.disturbance[i], b.disturbance[i], "disturbance." + channel);
  }
  EXPECT_EQ(a.controller.lambda, b.controller.lambda);
  EXPECT_EQ(a.controller.k1, b.controller.k1);
  EXPECT_EQ(a.controller.k2, b.controller.k2);
  EXPECT_EQ(a.controller.switching, b.controller.switching);
  EXPECT_EQ(a.controller.boundary_layer, b.controller.boundary_layer);
  EXPECT_EQ(a.controller.compensation, b.controller.compensation);
  EXPECT_EQ(a.controller.feedback, b.controller.feedback);
  EXPECT_EQ(a.observer.lambda, b.observer.lambda);
  EXPECT_EQ(a.observer.alpha, b.observer.alpha);
  EXPECT_EQ(a.observer.filter_tau, b.observer.filter_tau);
  EXPECT_EQ(a.observer.initial, b.observer.initial);
  EXPECT_EQ(a.output.file, b.output.file);
  EXPECT_EQ(a.output.every, b.output.every);
  EXPECT_EQ(a.output.trajectory, b.output.trajectory);
}

std::string fixture(std::string_view file) {
  return std::string(QUADSIM_SOURCE_DIR) + "/tests/configs/" + std::string(file);
}

const std::vector<Override> kNoOverrides;

// --- Accepted forms -------------------------------------------------------

TEST(ScenarioYaml, NameAloneGivesTheDefaults) {
  const Scenario loaded = load("name: plain\n");
  Scenario expected;
  expected.name = "plain";
  expect_same(loaded, expected);
}

TEST(ScenarioYaml, DefaultScenarioWithANameValidates) {
  Scenario scenario;
  scenario.name = "default";
  EXPECT_NO_THROW(validate(scenario));
}

TEST(ScenarioYaml, PerChannelScalarListAndMap) {
  const Scenario s = load(
      "name: t\n"
      "controller:\n"
      "  lambda: 3\n"
      "  k1: {default: 2, z: 3}\n"
      "  k2: {x: 5}\n"
      "observer:\n"
      "  lambda: [1, 2, 3, 4, 5, 6]\n"
      "  alpha: {psi: 3}\n");
  EXPECT_EQ(s.controller.lambda, filled(3.0));
  EXPECT_EQ(s.controller.k1, (PerChannel{2, 2, 2, 2, 2, 3}));
  // No `default`: omitted channels keep the key's own default (SPEC §10).
  EXPECT_EQ(s.controller.k2, (PerChannel{1, 1, 1, 5, 1, 1}));
  EXPECT_EQ(s.observer.lambda, (PerChannel{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(s.observer.alpha, (PerChannel{8, 8, 3, 8, 8, 8}));
}

TEST(ScenarioYaml, DisturbanceAllAppliesToChannelsNotNamed) {
  const Scenario s = load(
      "name: t\n"
      "disturbance:\n"
      "  all: {sines: [{amplitude: 1.3, omega: 0.5}]}\n"
      "  z: {offset: 2}\n");
  for (std::size_t i = 0; i < 5; ++i) {
    SCOPED_TRACE(kChannelNames[i]);
    ASSERT_EQ(s.disturbance[i].sines.size(), 1u);
    EXPECT_EQ(s.disturbance[i].sines[0].amplitude, 1.3);
    EXPECT_EQ(s.disturbance[i].sines[0].omega, 0.5);
    EXPECT_EQ(s.disturbance[i].sines[0].phase, 0.0);
  }
  EXPECT_EQ(s.disturbance[5].offset, 2.0);
  EXPECT_TRUE(s.disturbance[5].sines.empty());
  for (const Signal& reference : s.reference) EXPECT_TRUE(reference.is_zero());
}

TEST(ScenarioYaml, FrequencyInHertzBecomesOmega) {
  const Scenario s = load(
      "name: t\n"
      "reference:\n"
      "  x: {offset: 1, slope: 0.2, sines: [{amplitude: 2, frequency: 0.5, phase: 0.3}]}\n");
  const Signal& x = s.reference[static_cast<std::size_t>(Channel::x)];
  EXPECT_EQ(x.offset, 1.0);
  EXPECT_EQ(x.slope, 0.2);
  ASSERT_EQ(x.sines.size(), 1u);
  EXPECT_EQ(x.sines[0].amplitude, 2.0);
  EXPECT_DOUBLE_EQ(x.sines[0].omega, std::numbers::pi);  // 2 pi * 0.5 Hz
  EXPECT_EQ(x.sines[0].phase, 0.3);
}

TEST(ScenarioYaml, InitialStateUsesPlantLayout) {
  const Scenario s = load("name: t\ninitial_state: {x: 0.5, dz: -0.1, theta: 0.2}\n");
  PlantState expected{};
  expected[position_index(static_cast<std::size_t>(Channel::x))] = 0.5;
  expected[velocity_index(static_cast<std::size_t>(Channel::z))] = -0.1;
  expected[position_index(static_cast<std::size_t>(Channel::theta))] = 0.2;
  EXPECT_EQ(s.initial_state, expected);
}

TEST(ScenarioYaml, OutputSection) {
  const Scenario s = load("name: t\noutput: {file: out/a.h5, every: 3, trajectory: false}\n");
  EXPECT_EQ(s.output.file, "out/a.h5");
  EXPECT_EQ(s.output.every, 3);
  EXPECT_FALSE(s.output.trajectory);
}

TEST(ScenarioYaml, LoadsAFileWithEveryForm) {
  const Scenario s = load_scenario_file(fixture("rich.yaml"));
  EXPECT_EQ(s.name, "rich-case.v2+x");
  EXPECT_EQ(s.simulation.integrator, IntegratorKind::euler);
  EXPECT_EQ(s.vehicle.coupling, Coupling::as_printed);
  EXPECT_EQ(s.controller.k1, (PerChannel{1.5, 1.5, 1.5, 1.5, 1.5, 2}));
  EXPECT_EQ(s.observer.lambda, (PerChannel{16, 16, 20, 16, 16, 16}));
  EXPECT_EQ(s.controller.feedback, Feedback::true_state);
  EXPECT_EQ(s.observer.initial, ObserverInitial::zero);
  EXPECT_DOUBLE_EQ(s.disturbance[0].sines.at(0).omega, std::numbers::pi);
  EXPECT_EQ(s.disturbance[5].offset, -0.2);
}

// A '#' in a quoted scalar or a block scalar is text, not a comment.
TEST(ScenarioYaml, HashInAQuotedOrBlockScalarIsText) {
  EXPECT_EQ(load("name: q\ndescription: \"a # b\"   # it's {[\n").description, "a # b");
  EXPECT_EQ(load("name: q\ndescription: |\n  line one\n  # not a comment\n").description,
            "line one\n# not a comment\n");
}

// --- Malformed scenarios: each message names file:line:col and the key path ---

TEST(ScenarioYamlErrors, PositionsAfterCommentsAreAsWritten) {
  EXPECT_LOAD_ERROR(
      "name: x   # the name, with words {[ and quotes '\"\n"
      "simulation:    # how long\n"
      "  dt: -1.0     # a bad step\n",
      kNoOverrides, "case.yaml:3:7: simulation.dt = -1 must be > 0");
  // A syntax error: yaml-cpp's own message and position.
  EXPECT_LOAD_ERROR(
      "name: x   # the name\n"
      "reference:   # where to fly\n"
      "  x: {sines: [{amplitude: 1.0, omega: 2.0}   # no closing brace\n"
      "  z: {slope: 0.5}\n",
      kNoOverrides, "case.yaml:4:3: YAML syntax error: end of sequence flow not found");
}

TEST(ScenarioYamlErrors, UnknownTopLevelKeySuggestsNearest) {
  EXPECT_LOAD_ERROR("name: t\ndescriptoin: x\n", kNoOverrides,
                    "case.yaml:2:1: descriptoin: unknown key (did you mean 'description'?)");
}

TEST(ScenarioYamlErrors, UnknownNestedKeySuggestsNearest) {
  EXPECT_LOAD_ERROR("name: t\ncontroller:\n  lambda: 1\n  k11: 0.8\n", kNoOverrides,
                    "case.yaml:4:3: controller.k11: unknown key (did you mean 'k1'?)");
}

TEST(ScenarioYamlErrors, UnknownKeyFarFromAnyListsTheValidKeys) {
  EXPECT_LOAD_ERROR("name: t\noutput:\n  banana: 1\n", kNoOverrides,
                    "case.yaml:3:3: output.banana: unknown key "
                    "(expected one of: file, every, trajectory)");
}

TEST(ScenarioYamlErrors, UnknownKeyInsideASine) {
  EXPECT_LOAD_ERROR("name: t\nreference:\n  x: {sines: [{amplitud: 1, omega: 1}]}\n",
                    kNoOverrides,
                    "case.yaml:3:16: reference.x.sines.0.amplitud: unknown key "
                    "(did you mean 'amplitude'?)");
}

TEST(ScenarioYamlErrors, UnknownKeyInAFileNamesTheFile) {
  const std::string path = fixture("unknown_key.yaml");
  try {
    load_scenario_file(path);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& error) {
    EXPECT_PRED_FORMAT2(::testing::IsSubstring,
                        path + ":4:3: controller.k11: unknown key (did you mean 'k1'?)",
                        error.what());
  }
}

TEST(ScenarioYamlErrors, StringWhereNumberExpected) {
  EXPECT_LOAD_ERROR("name: t\nsimulation:\n  dt: fast\n", kNoOverrides,
                    "case.yaml:3:7: simulation.dt: expected a number, got 'fast'");
}

TEST(ScenarioYamlErrors, QuotedNumberIsAString) {
  EXPECT_LOAD_ERROR("name: t\nvehicle:\n  mass: \"1.4\"\n", kNoOverrides,
                    "case.yaml:3:9: vehicle.mass: expected a number, "
                    "got the quoted string \"1.4\"");
}

TEST(ScenarioYamlErrors, MapWhereListExpected) {
  EXPECT_LOAD_ERROR("name: t\nvehicle:\n  inertia: {a: 1}\n", kNoOverrides,
                    "case.yaml:3:12: vehicle.inertia: expected a list of 3 numbers, got a map");
}

TEST(ScenarioYamlErrors, ListWhereMapExpected) {
  EXPECT_LOAD_ERROR("name: t\ncontroller: [1, 2]\n", kNoOverrides,
                    "case.yaml:2:13: controller: expected a map, got a list");
}

TEST(ScenarioYamlErrors, BoolMustBeTrueOrFalse) {
  EXPECT_LOAD_ERROR("name: t\ncontroller:\n  compensation: yes\n", kNoOverrides,
                    "case.yaml:3:17: controller.compensation: expected true or false, got 'yes'");
}

TEST(ScenarioYamlErrors, IntegerExpected) {
  EXPECT_LOAD_ERROR("name: t\noutput:\n  every: 2.5\n", kNoOverrides,
                    "case.yaml:3:10: output.every: expected an integer, got '2.5'");
}

TEST(ScenarioYamlErrors, BadEnumListsTheChoices) {
  EXPECT_LOAD_ERROR("name: t\nsimulation:\n  integrator: rk5\n", kNoOverrides,
                    "case.yaml:3:15: simulation.integrator: 'rk5' is not a valid choice "
                    "(expected one of: rk4, euler)");
  EXPECT_LOAD_ERROR("name: t\ncontroller: {switching: sgn}\n", kNoOverrides,
                    "(expected one of: sign, tanh, sat)");
}

TEST(ScenarioYamlErrors, PerChannelListOfFive) {
  EXPECT_LOAD_ERROR("name: t\ncontroller:\n  k1: [1, 1, 1, 1, 1]\n", kNoOverrides,
                    "case.yaml:3:7: controller.k1: expected 6 values (phi, theta, psi, x, y, z), "
                    "got 5");
}

TEST(ScenarioYamlErrors, PerChannelMapWithUnknownChannel) {
  EXPECT_LOAD_ERROR("name: t\nobserver:\n  alpha: {default: 8, yaw: 3}\n", kNoOverrides,
                    "case.yaml:3:23: observer.alpha.yaw: unknown key");
}

TEST(ScenarioYamlErrors, BothOmegaAndFrequency) {
  EXPECT_LOAD_ERROR(
      "name: t\nreference:\n  x: {sines: [{amplitude: 1, omega: 1, frequency: 0.2}]}\n",
      kNoOverrides,
      "case.yaml:3:40: reference.x.sines.0.frequency: give either omega [rad/s] or "
      "frequency [Hz], not both");
}

TEST(ScenarioYamlErrors, SineWithoutOmegaOrFrequency) {
  EXPECT_LOAD_ERROR("name: t\nreference:\n  x: {sines: [{amplitude: 1}]}\n", kNoOverrides,
                    "case.yaml:3:15: reference.x.sines.0: a sine needs omega [rad/s] or "
                    "frequency [Hz]");
}

TEST(ScenarioYamlErrors, MisspeltKeyIsReportedBeforeTheKeyItLeavesMissing) {
  EXPECT_LOAD_ERROR("name: t\nreference:\n  x: {sines: [{amplitude: 1, omgea: 2}]}\n",
                    kNoOverrides,
                    "case.yaml:3:30: reference.x.sines.0.omgea: unknown key "
                    "(did you mean 'omega'?)");
  EXPECT_LOAD_ERROR("nme: t\n", kNoOverrides,
                    "case.yaml:1:1: nme: unknown key (did you mean 'name'?)");
}

TEST(ScenarioYamlErrors, DtNotDividingDuration) {
  EXPECT_LOAD_ERROR("name: t\nsimulation:\n  duration: 1.0\n  dt: 0.3\n", kNoOverrides,
                    "case.yaml:4:7: simulation.dt = 0.3 does not divide simulation.duration");
}

TEST(ScenarioYamlErrors, FilterTauNotAboveDt) {
  EXPECT_LOAD_ERROR("name: t\nobserver:\n  filter_tau: 1.0e-4\n", kNoOverrides,
                    "case.yaml:3:15: observer.filter_tau = 0.0001 must be > simulation.dt");
}

TEST(ScenarioYamlErrors, NegativeGainPointsAtTheChannel) {
  // In a list: the element.
  EXPECT_LOAD_ERROR("name: t\ncontroller:\n  k1: [1, 1, -0.5, 1, 1, 1]\n", kNoOverrides,
                    "case.yaml:3:14: controller.k1.psi = -0.5 must be >= 0");
  // In a map: the channel's value.
  EXPECT_LOAD_ERROR("name: t\ncontroller:\n  k2: {default: 2, psi: -1}\n", kNoOverrides,
                    "case.yaml:3:25: controller.k2.psi = -1 must be >= 0");
  // A channel taking `default`: the default's value.
  EXPECT_LOAD_ERROR("name: t\nobserver:\n  alpha: {default: -3, x: 1}\n", kNoOverrides,
                    "case.yaml:3:20: observer.alpha.phi = -3 must be >= 0");
  // A scalar for all six: the scalar.
  EXPECT_LOAD_ERROR("name: t\ncontroller:\n  lambda: -2\n", kNoOverrides,
                    "case.yaml:3:11: controller.lambda.phi = -2 must be >= 0");
}

TEST(ScenarioYamlErrors, NonFiniteNumbers) {
  EXPECT_LOAD_ERROR("name: t\nvehicle:\n  mass: .nan\n", kNoOverrides,
                    "case.yaml:3:9: vehicle.mass: must be a finite number, got '.nan'");
  EXPECT_LOAD_ERROR("name: t\nreference:\n  z: {slope: -.inf}\n", kNoOverrides,
                    "case.yaml:3:14: reference.z.slope: must be a finite number, got '-.inf'");
  EXPECT_LOAD_ERROR("name: t\nvehicle:\n  gravity: 1e999\n", kNoOverrides,
                    "case.yaml:3:12: vehicle.gravity: '1e999' is out of range");
}

TEST(ScenarioYamlErrors, DuplicateKey) {
  EXPECT_LOAD_ERROR("name: t\nsimulation:\n  dt: 0.001\n  dt: 0.002\n", kNoOverrides,
                    "case.yaml:4:3: simulation.dt: duplicate key (first given at line 3)");
}

TEST(ScenarioYamlErrors, SyntaxErrorHasLineAndColumn) {
  EXPECT_LOAD_ERROR("name: t\ncontroller: {k1: 1\nobserver: {}\n", kNoOverrides,
                    "case.yaml:3:9: YAML syntax error:");
}

TEST(ScenarioYamlErrors, MissingName) {
  EXPECT_LOAD_ERROR("description: no name\n", kNoOverrides,
                    "case.yaml:1:1: name: required key is missing");
}

TEST(ScenarioYamlErrors, NameMustBeAFileName) {
  EXPECT_LOAD_ERROR("name: a/b\n", kNoOverrides, "case.yaml:1:7: name 'a/b' must be non-empty");
}

TEST(ScenarioYamlErrors, AttitudeModeRefusesRollAndPitchReferences) {
  EXPECT_LOAD_ERROR(
      "name: t\nvehicle:\n  horizontal: attitude\nreference:\n  theta: {offset: 0.1}\n",
      kNoOverrides,
      "case.yaml:5:10: reference.theta cannot be set when vehicle.horizontal = 'attitude': the "
      "theta reference is computed from the position law's ux, uy and filtered (SPEC §5.4)");
}

TEST(ScenarioYamlErrors, EmptyOrNonMapDocument) {
  EXPECT_LOAD_ERROR("", kNoOverrides, "case.yaml: the scenario is empty");
  EXPECT_LOAD_ERROR("# only a comment\n", kNoOverrides, "case.yaml: the scenario is empty");
  EXPECT_LOAD_ERROR("- name\n", kNoOverrides,
                    "case.yaml:1:1: expected a map of keys at the top level, got a list");
}

TEST(ScenarioYamlErrors, MissingFile) {
  try {
    load_scenario_file("/nonexistent/quadsim/case.yaml");
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& error) {
    EXPECT_STREQ(error.what(), "/nonexistent/quadsim/case.yaml: scenario file not found");
  }
}

// --- Overrides (--set) ------------------------------------------------------

const std::string kWithDisturbance =
    "name: t\n"
    "controller:\n"
    "  k1: 1\n"
    "disturbance:\n"
    "  all: {sines: [{amplitude: 1.3, omega: 0.5}]}\n";

TEST(ScenarioYamlOverrides, ParseSplitsAtTheFirstEquals) {
  const Override parsed = parse_override("description=a=b");
  EXPECT_EQ(parsed.key, "description");
  EXPECT_EQ(parsed.value, "a=b");
  EXPECT_THROW(parse_override("controller.k1"), ScenarioError);
  EXPECT_THROW(parse_override("=1"), ScenarioError);
}

TEST(ScenarioYamlOverrides, ScalarValue) {
  const Scenario s = load(kWithDisturbance, {{"controller.k1", "0.8"}});
  EXPECT_EQ(s.controller.k1, filled(0.8));
}

// A value is_plain_number accepts skips the YAML parser: it must be one that the
// parser reads as the plain scalar of its own text.
TEST(ScenarioYamlOverrides, PlainNumbersAreTheirOwnScalar) {
  for (const char* text : {"0", "0.8", "-2", "+2", ".5", "-.5", "1.", "1e3", "2.5E-3", "007"}) {
    EXPECT_TRUE(is_plain_number(text)) << text;
    const YAML::Node parsed = YAML::Load(text);
    ASSERT_TRUE(parsed.IsScalar()) << text;
    EXPECT_EQ(parsed.Scalar(), text);
    EXPECT_NE(parsed.Tag(), "!");
  }
  for (const char* text :
       {"", "-", ".", "+", "e3", "1e", "1e999", "--1", "1-2", "0x10", "1_000", ".inf", "nan",
        "1 ", " 1", "'1'", "[1]", "1 # two"}) {
    EXPECT_FALSE(is_plain_number(text)) << text;
  }
  // Through --set: the same scenario as the parser's node, and its errors.
  EXPECT_EQ(load(kWithDisturbance, {{"controller.k1", "+2"}}).controller.k1, filled(2.0));
  EXPECT_EQ(load(kWithDisturbance, {{"description", "1.50"}}).description, "1.50");
  const std::vector<Override> out_of_range{{"controller.k1", "1e999"}};
  EXPECT_LOAD_ERROR(kWithDisturbance, out_of_range,
                    "--set controller.k1=1e999: controller.k1: '1e999' is out of range");
}

TEST(ScenarioYamlOverrides, ValueParsedAsList) {
  const Scenario s = load(kWithDisturbance, {{"controller.k1", "[1,1,1,2,2,2]"}});
  EXPECT_EQ(s.controller.k1, (PerChannel{1, 1, 1, 2, 2, 2}));
}

TEST(ScenarioYamlOverrides, IntegerSegmentIndexesAList) {
  const Scenario s = load(kWithDisturbance, {{"disturbance.all.sines.0.amplitude", "10"}});
  for (const Signal& d : s.disturbance) {
    ASSERT_EQ(d.sines.size(), 1u);
    EXPECT_EQ(d.sines[0].amplitude, 10.0);
    EXPECT_EQ(d.sines[0].omega, 0.5);
  }
}

TEST(ScenarioYamlOverrides, AppliedInOrderAndCreatingMissingMaps) {
  const Scenario s = load("name: t\n", {{"output.every", "5"},
                                        {"observer.alpha.psi", "3"},
                                        {"output.every", "7"}});
  EXPECT_EQ(s.output.every, 7);
  EXPECT_EQ(s.observer.alpha, (PerChannel{8, 8, 3, 8, 8, 8}));
}

TEST(ScenarioYamlOverrides, UnknownKeyIsTheSameErrorAtTheSet) {
  EXPECT_EQ(load_error(kWithDisturbance, {{"controller.k11", "0.8"}}),
            "--set controller.k11=0.8: controller.k11: unknown key (did you mean 'k1'?)");
  EXPECT_EQ(load_error(kWithDisturbance, {{"contrller.k1", "1"}}),
            "--set contrller.k1=1: contrller: unknown key (did you mean 'controller'?)");
}

TEST(ScenarioYamlOverrides, RangeErrorPointsAtTheSet) {
  EXPECT_LOAD_ERROR(kWithDisturbance, (std::vector<Override>{{"controller.k1", "[1,1,1,1,1,-2]"}}),
                    "--set controller.k1=[1,1,1,1,1,-2]: controller.k1.z = -2 must be >= 0");
  EXPECT_LOAD_ERROR(kWithDisturbance, (std::vector<Override>{{"simulation.dt", "0.7"}}),
                    "--set simulation.dt=0.7: simulation.dt = 0.7 does not divide");
}

TEST(ScenarioYamlOverrides, TypeErrorPointsAtTheSet) {
  EXPECT_LOAD_ERROR(kWithDisturbance, (std::vector<Override>{{"controller.switching", "fast"}}),
                    "--set controller.switching=fast: controller.switching: 'fast' is not a "
                    "valid choice");
}

TEST(ScenarioYamlOverrides, AnAllThatEveryChannelOverridesIsRefusedWhereItWasSet) {
  const std::string every_channel =
      "name: t\n"
      "disturbance:\n"
      "  phi: {offset: 1}\n  theta: {offset: 1}\n  psi: {offset: 1}\n"
      "  x: {offset: 1}\n  y: {offset: 1}\n  z: {offset: 1}\n";
  EXPECT_EQ(load_error(every_channel, {{"disturbance.all.offset", "2"}}),
            "--set disturbance.all.offset=2: disturbance.all: applies to no channel: every "
            "channel is given by name; remove it or a channel");
  // One channel left to it, and `all` is fine.
  const std::string five_channels =
      "name: t\n"
      "disturbance:\n"
      "  phi: {offset: 1}\n  theta: {offset: 1}\n  psi: {offset: 1}\n"
      "  x: {offset: 1}\n  y: {offset: 1}\n  all: {offset: 2}\n";
  EXPECT_EQ(load_error(five_channels), "");
}

TEST(ScenarioYamlOverrides, ListIndexOutOfRange) {
  EXPECT_EQ(load_error(kWithDisturbance, {{"disturbance.all.sines.1.amplitude", "10"}}),
            "--set disturbance.all.sines.1.amplitude=10: disturbance.all.sines: index 1 is out "
            "of range (the list has 1 items)");
  EXPECT_LOAD_ERROR(kWithDisturbance, (std::vector<Override>{{"reference.x.sines.0.omega", "1"}}),
                    "--set reference.x.sines.0.omega=1: reference.x.sines: there is no list to "
                    "index with '0'");
}

TEST(ScenarioYamlOverrides, CannotSetInsideASingleValue) {
  EXPECT_LOAD_ERROR(kWithDisturbance, (std::vector<Override>{{"controller.k1.phi", "2"}}),
                    "--set controller.k1.phi=2: controller.k1: is a single value; cannot set "
                    "'phi' inside it");
}

TEST(ScenarioYamlOverrides, ValueThatIsNotYaml) {
  EXPECT_LOAD_ERROR(kWithDisturbance, (std::vector<Override>{{"controller.k1", "[1, 2"}}),
                    "--set controller.k1=[1, 2: controller.k1: the value is not valid YAML");
}

// --- Round trip ---------------------------------------------------------------

Scenario rich_scenario() {
  Scenario s;
  s.name = "rich-1.0+b";
  s.description = "quotes \" and 'single', a colon: and\na newline";
  s.simulation = {2.5, 1.0e-4, IntegratorKind::euler};
  s.vehicle.mass = 1.0 / 3.0;
  s.vehicle.gravity = 9.80665;
  s.vehicle.inertia = {0.0116, 1.0e-20, 12345.678901234567};
  s.vehicle.arm_length = 0.065;
  s.vehicle.coupling = Coupling::as_printed;
  for (std::size_t i = 0; i < kPlantStates; ++i) {
    s.initial_state[i] = 0.1 * static_cast<double>(i) - 0.35;
  }
  s.reference[0].sines = {{0.1, 0.4, 0.0}};
  s.reference[2].sines = {{std::numbers::pi / 6.0, 0.6, 0.0}, {0.01, 2.0 * std::numbers::pi, -1.0}};
  s.reference[5].slope = 0.5;
  s.reference[3].offset = -7.25e-3;
  for (std::size_t i = 0; i < kChannels; ++i) {
    s.disturbance[i].sines = {{1.3, 0.6 + 0.1 * static_cast<double>(i), 0.0}};
  }
  s.controller.lambda = {1, 2, 3, 4, 5, 6.5};
  s.controller.k1 = filled(0.8);
  s.controller.k2 = {1e-4, 0.065, 0.1, 0.2, 0.3, 1e5};
  s.controller.switching = Switching::sat;
  s.controller.boundary_layer = 0.01;
  s.controller.compensation = false;
  s.controller.feedback = Feedback::true_state;
  s.observer.lambda = {16, 16, 20, 16, 16, 16};
  s.observer.alpha = filled(9.5);
  s.observer.filter_tau = 0.0650000001;
  s.observer.initial = ObserverInitial::zero;
  s.output = {"out dir/rich.h5", 3, false};
  return s;
}

TEST(ScenarioYamlRoundTrip, DefaultScenario) {
  Scenario s;
  s.name = "default";
  const std::string yaml = to_yaml(s);
  expect_same(load(yaml), s);
  // Every key is written, omega never frequency, channels never `all`.
  for (std::string_view key :
       {"description:", "duration: 15", "dt: 0.0001", "integrator: rk4", "inertia: [0.0116, "
        "0.0116, 0.0232]", "coupling: rigid_body", "horizontal: virtual", "dphi: 0", "dz: 0",
        "  x: {offset: 0, slope: 0, sines: []}", "lambda: 16", "alpha: 8", "filter_tau: 0.065",
        "initial: measured", "file: \"\"", "every: 10", "trajectory: true", "switching: sign",
        "boundary_layer: 0.1", "compensation: true", "feedback: observer"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << " missing in\n" << yaml;
  }
  EXPECT_EQ(yaml.find("all:"), std::string::npos) << yaml;
  EXPECT_EQ(yaml.find("frequency"), std::string::npos) << yaml;
}

TEST(ScenarioYamlRoundTrip, RichScenario) {
  const Scenario s = rich_scenario();
  ASSERT_NO_THROW(validate(s));
  const std::string yaml = to_yaml(s);
  SCOPED_TRACE(yaml);
  expect_same(load(yaml), s);
  EXPECT_NE(yaml.find("k1: 0.8\n"), std::string::npos);  // uniform per-channel: a scalar
  EXPECT_NE(yaml.find("k2: [0.0001, 0.065, 0.1, 0.2, 0.3, 100000]"), std::string::npos);
}

TEST(ScenarioYamlRoundTrip, StringsAreDoubleQuotedAsTheEmitterQuotesThem) {
  // Every printable ASCII character (those to_yaml only encloses, and '"' and
  // '\\' it escapes through the emitter), at either end and inside, then
  // controls and UTF-8.
  std::vector<std::string> texts = {"", " ", "  lead and trail  ", "\t", "a\nb", "\x01",
                                    "\x7f", "caf\xc3\xa9", "\xef\xbb\xbf", "\xc2\xa0"};
  for (char c = 0x20; c <= 0x7e; ++c) {
    texts.push_back(std::string(1, c));
    texts.push_back(fmt::format("a{}b {}", c, c));
  }
  for (const std::string& text : texts) {
    SCOPED_TRACE(text);
    Scenario s;
    s.name = text;
    s.output.file = text + ".h5";
    YAML::Emitter name;
    name << YAML::DoubleQuoted << s.name;
    YAML::Emitter file;
    file << YAML::DoubleQuoted << s.output.file;
    const std::string yaml = fmt::format("\n{}", to_yaml(s));  // every key after a line break
    EXPECT_NE(yaml.find(fmt::format("\nname: {}\n", name.c_str())), std::string::npos) << yaml;
    EXPECT_NE(yaml.find(fmt::format("\n  file: {}\n", file.c_str())), std::string::npos) << yaml;
  }
}

TEST(ScenarioYamlRoundTrip, LoadedFilesSurviveTheTrip) {
  std::vector<std::string> paths = {fixture("rich.yaml")};
  for (int i = 1; i <= 4; ++i) {
    paths.push_back(fmt::format("{}/configs/case{}.yaml", QUADSIM_SOURCE_DIR, i));
  }
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    const Scenario s = load_scenario_file(path);
    const std::string yaml = to_yaml(s);
    expect_same(load(yaml), s);
    EXPECT_EQ(to_yaml(load(yaml)), yaml);  // the emitted text is a fixed point
  }
}


// --- ScenarioSource: parsed once, the loader's results and errors ----------

/// What ScenarioSource(text).scenario(overrides) throws ("" if nothing).
std::string source_error(const ScenarioSource& source, const std::vector<Override>& overrides) {
  try {
    static_cast<void>(source.scenario(overrides));
  } catch (const ScenarioError& error) {
    return error.what();
  }
  return "";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ScenarioSource, GivesWhatTheLoaderGivesForEveryOverride) {
  std::vector<std::string> paths = {fixture("rich.yaml")};
  for (int i = 1; i <= 4; ++i) {
    paths.push_back(fmt::format("{}/configs/case{}.yaml", QUADSIM_SOURCE_DIR, i));
  }
  const std::vector<std::vector<Override>> runs = {
      {},
      {{"controller.k1", "0.8"}, {"controller.lambda", "[1,2,3,4,5,6]"}},
      {{"observer.alpha", "[3, 4, 5, 6, 7, 8]"}, {"output.every", "7"}},
      {{"simulation.duration", "0.5"}, {"name", "other"}},
      {},  // after overrides: the parsed tree was not changed by them
  };
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    const std::string text = read_file(path);
    const ScenarioSource source(text, path);
    for (const std::vector<Override>& overrides : runs) {
      const Scenario expected = load_scenario_string(text, path, overrides);
      const Scenario got = source.scenario(overrides);
      expect_same(got, expected);
      EXPECT_EQ(to_yaml(got), to_yaml(expected));
    }
  }
}

TEST(ScenarioSource, ACopyReusedRunAfterRunGivesWhatAFreshOneGives) {
  // A thread keeps its copy of a source's tree and copies again what the last
  // overrides touched: sections the base lacks, whole sections, list items, a
  // failing run, another source between two calls, and more runs than a copy serves.
  const std::string path = fmt::format("{}/configs/case3.yaml", QUADSIM_SOURCE_DIR);
  const std::string text = read_file(path);
  const std::string other_path = fmt::format("{}/configs/case1.yaml", QUADSIM_SOURCE_DIR);
  const std::string other_text = read_file(other_path);
  const ScenarioSource source(text, path);
  const ScenarioSource other(other_text, other_path);
  const std::vector<std::vector<Override>> runs = {
      {{"sensors.noise", "0.01"}, {"controller.k1", "0.8"}},
      {{"controller.k2", "0.9"}},  // sensors back to none, k1 back to the base's
      {{"controller", "{k1: 2, k2: 3, lambda: 4}"}},
      {{"disturbance.phi.sines.0.amplitude", "0.25"}},
      {{"controller.k1", "-1"}},  // refused: the copy is made again
      {{"seed", "7"}, {"output.every", "3"}},
      {},
  };
  // The source's scenario (its text, or its error) against the loader's.
  const auto expect_loaders = [](const ScenarioSource& from, const std::string& yaml,
                                 const std::string& name, const std::vector<Override>& overrides) {
    std::string refused;
    std::string expected;
    try {
      expected = to_yaml(load_scenario_string(yaml, name, overrides));
    } catch (const ScenarioError& error) {
      refused = error.what();
    }
    if (!refused.empty()) {
      EXPECT_EQ(source_error(from, overrides), refused);
    } else {
      EXPECT_EQ(to_yaml(from.scenario(overrides)), expected);
    }
  };
  for (int round = 0; round < 12; ++round) {  // 84 calls: past the runs a copy serves
    for (const std::vector<Override>& overrides : runs) {
      SCOPED_TRACE(fmt::format("round {}, {} overrides", round, overrides.size()));
      expect_loaders(source, text, path, overrides);
      if (round % 3 == 0) expect_loaders(other, other_text, other_path, overrides);
    }
  }
}

TEST(ScenarioSource, RunsWithTheLastRunsKeysGiveWhatAFreshCopyGives) {
  // Runs with the same override keys as the run before take the copy as that
  // run left it: whole maps replaced and then set inside, sections the base
  // lacks, list items, a refused run, and a run whose keys cannot be set where
  // the last run's values left the tree (the text is read again).
  const std::string path = fmt::format("{}/configs/case3.yaml", QUADSIM_SOURCE_DIR);
  const std::string text = read_file(path);
  const ScenarioSource source(text, path);
  const std::vector<std::vector<std::vector<Override>>> sweeps = {
      {{{"controller", "{k1: 2, k2: 3, lambda: 4}"}, {"controller.k1", "0.7"}},
       {{"controller", "{k2: 5}"}, {"controller.k1", "0.9"}},
       {{"controller", "{k1: 1}"}, {"controller.k1", "1.5"}}},
      {{{"controller.k1", "0.8"}, {"controller", "{k1: 2, k2: 3}"}},
       {{"controller.k1", "0.5"}, {"controller", "{k2: 1}"}}},
      {{{"sensors.noise", "0.01"}}, {{"sensors.noise", "0.02"}}},
      {{{"disturbance.phi.sines.0.amplitude", "0.25"}},
       {{"disturbance.phi.sines.0.amplitude", "0.5"}}},
      {{{"controller.k1", "0.8"}}, {{"controller.k1", "-1"}}, {{"controller.k1", "0.6"}}},
      {{{"disturbance.phi.sines.0.amplitude", "0.25"}, {"disturbance", "{}"}},
       {{"disturbance.phi.sines.0.amplitude", "0.5"}, {"disturbance", "{}"}}},
  };
  for (std::size_t k = 0; k < sweeps.size(); ++k) {
    for (int round = 0; round < 2; ++round) {
      for (const std::vector<Override>& overrides : sweeps[k]) {
        SCOPED_TRACE(fmt::format("sweep {}, round {}, {}={}", k, round, overrides.front().key,
                                 overrides.front().value));
        std::string expected;
        try {
          expected = to_yaml(load_scenario_string(text, path, overrides));
        } catch (const ScenarioError& error) {
          EXPECT_EQ(source_error(source, overrides), error.what());
          continue;
        }
        EXPECT_EQ(to_yaml(source.scenario(overrides)), expected);
      }
    }
  }
}

TEST(ScenarioSource, ThrowsTheLoadersErrorsWithLinesAndColumns) {
  const std::vector<std::pair<std::string, std::vector<Override>>> cases = {
      {"name: t\ncontroller:\n  k11: 1\n", {}},
      {kWithDisturbance, {{"controller.k11", "0.8"}}},
      {kWithDisturbance, {{"controller.k1", "[1,1,1,1,1,-2]"}}},
      {kWithDisturbance, {{"controller.k1", "[1, 2"}}},
      {"name: t\nsimulation: {dt: 0.7}\n", {}},
      {"name: [unclosed\n", {}},  // no tree: every call parses the text
      {"", {}},
      {"- a list\n", {}},
  };
  for (const auto& [text, overrides] : cases) {
    SCOPED_TRACE(text);
    const std::string expected = load_error(text, overrides);
    ASSERT_FALSE(expected.empty());
    const ScenarioSource source(text, std::string(kSource));
    EXPECT_EQ(source_error(source, overrides), expected);
    EXPECT_EQ(source_error(source, overrides), expected);  // and again, the same
  }
}

TEST(ScenarioSource, ThreadsShareOneSource) {
  const std::string path = fmt::format("{}/configs/case3.yaml", QUADSIM_SOURCE_DIR);
  const std::string text = read_file(path);
  const ScenarioSource source(text, path);
  constexpr int kRuns = 50;
  std::vector<std::string> yaml(2 * kRuns);
  {
    std::vector<std::jthread> threads;
    for (int t = 0; t < 2; ++t) {
      threads.emplace_back([&, t] {
        for (int i = 0; i < kRuns; ++i) {
          const int run = t * kRuns + i;
          const std::vector<Override> overrides = {{"controller.k1", fmt::format("{}", 0.5 + run)}};
          yaml[run] = to_yaml(source.scenario(overrides));
        }
      });
    }
  }
  for (int run = 0; run < 2 * kRuns; ++run) {
    const std::vector<Override> overrides = {{"controller.k1", fmt::format("{}", 0.5 + run)}};
    EXPECT_EQ(yaml[run], to_yaml(load_scenario_string(text, path, overrides))) << "run " << run;
  }
}

}  // namespace
}  // namespace quadsim::io
