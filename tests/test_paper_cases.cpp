// The paper's claims (SPEC §11) as assertions on configs/case1..4.yaml, run
// exactly as shipped.
#include <gtest/gtest.h>

#include <string>

#include "quadsim/core/simulation.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim {
namespace {

enum : std::size_t { kPhi = 0, kTheta, kPsi, kX, kY, kZ };

MetricTables run_case(int number) {
  const std::string path = std::string(QUADSIM_SOURCE_DIR) + "/configs/case" +
                           std::to_string(number) + ".yaml";
  const Scenario scenario = io::load_scenario_file(path);
  RunOptions options;
  options.record = false;
  const RunResult result = simulate(scenario, options, nullptr);
  EXPECT_EQ(result.status, RunStatus::completed) << result.status_detail;
  return result.metrics;
}

TEST(PaperCase1, WithoutCompensationTheErrorsStayLarge) {
  // k1 = 1 < 1.3: the sliding surfaces cannot be enforced; the paper's Table 2
  // has ISE 0.10-0.62 on every channel.
  const MetricTables m = run_case(1);
  for (std::size_t i : {kPhi, kTheta, kPsi, kX, kZ}) {
    EXPECT_GT(m.tracking[i].ISE, 0.07) << kChannelNames[i];
    EXPECT_LT(m.tracking[i].ISE, 0.2) << kChannelNames[i];
  }
  EXPECT_GT(m.tracking[kY].ISE, 0.3);  // y also carries its initial offset cos(0) = 1
  // Oscillatory, not converging: the error swings by more than 0.1 and its RMS
  // over the whole run stays above 0.05.
  for (std::size_t i : {kPhi, kTheta, kPsi, kZ}) {
    EXPECT_GT(m.tracking[i].max_abs, 0.1) << kChannelNames[i];
    EXPECT_GT(m.tracking[i].RMSE, 0.05) << kChannelNames[i];
  }
}

TEST(PaperCase2, CompensationCutsTheErrorsByOneToThreeOrders) {
  const MetricTables without = run_case(1);
  const MetricTables with = run_case(2);
  for (std::size_t i : {kPhi, kTheta, kPsi, kZ}) {
    const double ratio = without.tracking[i].ISE / with.tracking[i].ISE;
    EXPECT_GE(ratio, 10.0) << kChannelNames[i];
    EXPECT_LE(ratio, 1e4) << kChannelNames[i];
  }
  // x and y are dominated by their initial velocity and position errors, which
  // compensation does not remove: still better, by less.
  EXPECT_LT(with.tracking[kX].ISE, without.tracking[kX].ISE);
  EXPECT_LT(with.tracking[kY].ISE, without.tracking[kY].ISE);
  // FIT ~ 96.5 % on every channel (paper: 96.56-96.57 %).
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_NEAR(with.disturbance[i].FIT, 96.5, 0.2) << kChannelNames[i];
  }
}

TEST(PaperCase3, TrackingHoldsAndFitFallsWithFrequency) {
  const MetricTables case1 = run_case(1);
  const MetricTables m = run_case(3);
  for (std::size_t i : {kPhi, kTheta, kPsi, kZ}) {
    EXPECT_LT(m.tracking[i].ISE, case1.tracking[i].ISE / 10.0) << kChannelNames[i];
  }
  // Frequencies rise 0.6 ... 1.1 rad/s from phi to z; the filter lag grows, FIT falls.
  for (std::size_t i = 1; i < kChannels; ++i) {
    EXPECT_LT(m.disturbance[i].FIT, m.disturbance[i - 1].FIT) << kChannelNames[i];
  }
  for (std::size_t i = 0; i < kChannels; ++i) {
    EXPECT_GT(m.disturbance[i].FIT, 92.0) << kChannelNames[i];
    EXPECT_LT(m.disturbance[i].FIT, 96.0) << kChannelNames[i];
  }
}

TEST(PaperCase4, TanhKeepsTrackingAndCutsChatteringByTwoOrders) {
  const MetricTables sign = run_case(3);
  const MetricTables smooth = run_case(4);
  for (std::size_t i = 0; i < kChannels; ++i) {
    // Tracking close to case 3: the integrated error at most 2.5 times larger
    // (the boundary layer trades a little accuracy for smoothness).
    EXPECT_LT(smooth.tracking[i].IAE, 2.5 * sign.tracking[i].IAE) << kChannelNames[i];
    // Reconstruction unchanged to 0.1 %.
    EXPECT_NEAR(smooth.disturbance[i].FIT, sign.disturbance[i].FIT, 0.1) << kChannelNames[i];
  }
  for (std::size_t j = 0; j < kInputs; ++j) {
    EXPECT_GE(sign.control[j].total_variation / smooth.control[j].total_variation, 100.0)
        << kInputNames[j];
  }
}

}  // namespace
}  // namespace quadsim
