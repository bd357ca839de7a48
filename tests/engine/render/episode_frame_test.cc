#include "render/episode_frame.h"

#include <gtest/gtest.h>

#include "core/episode_record_json.h"
#include "render/episode_frame_json.h"

namespace lakewatch {
namespace {

// A 3 x 4 lake, all water but one corner, two agents, three recorded steps; only the
// last step kept no maps of its own (the record's final maps stand in for it).
struct TinyEpisode {
  GridMap map{"tiny", 3, 4, {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0}};
  EpisodeRecord record;
  TinyEpisode() {
    record.planner = "lawnmower";
    record.sds = {0.01, 0.2};
    record.ground_truth.assign(12, 0.5);
    for (int t = 0; t < 3; ++t) {
      StepRecord& s = record.steps.emplace_back();
      s.t = t;
      s.positions = {{0, t}, {2, 0}};
      s.metrics.rmse = 0.1 / (t + 1);
      s.actions = {t == 0 ? -1 : 2, t == 0 ? -1 : 0};
      s.readings = {0.5, std::nullopt};
      s.rewards = {0.0, 0.0};
      s.active = {true, true};
      s.distances = {static_cast<double>(t), 0.0};
      if (t < 2) {
        s.mean.assign(12, 0.25f * static_cast<float>(t));
        s.stddev.assign(12, 0.38f);
      }
    }
    record.final_mean.assign(12, 0.9);
    record.final_std.assign(12, 0.095);
  }
};

TEST(FrameRequest, NamesAreReadOnceAndBadOnesAreRefusedInWords) {
  const FrameRequest u = ParseFrameRequest("uncertainty,trajectories").take();
  EXPECT_EQ(u.layer, FrameLayer::kUncertainty);
  EXPECT_TRUE(u.trajectories);
  const FrameRequest t = ParseFrameRequest("trajectories").take();
  EXPECT_EQ(t.layer, FrameLayer::kMean);
  EXPECT_TRUE(t.trajectories);
  EXPECT_FALSE(ParseFrameRequest("knowledge").value().trajectories);

  const Result<FrameRequest> sky = ParseFrameRequest("sky");
  ASSERT_FALSE(sky.ok());
  EXPECT_EQ(sky.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(sky.message().find("\"sky\" is not a layer"), std::string::npos);
  EXPECT_EQ(sky.message().find("--"), std::string::npos) << "no CLI flag in engine words";
  EXPECT_FALSE(ParseFrameRequest("trajectories,trajectories").ok());
  EXPECT_FALSE(ParseFrameRequest("mean,knowledge").ok());
}

TEST(BuildFrame, DrawsTheStepsOwnMapsAndPathsUpToIt) {
  TinyEpisode e;
  const EpisodeFrame f =
      BuildFrame(FrameSource(e.map, e.record, 1), ParseFrameRequest("mean,trajectories").take())
          .take();
  EXPECT_EQ(f.text.title, "tiny | lawnmower | step 1 | RMSE 0.0500");
  EXPECT_EQ(f.text.colorbar_label, "GP mean");
  EXPECT_EQ(f.text.legend, (std::vector<std::string>{"SD 0.010", "SD 0.200"}));
  ASSERT_EQ(f.snapshot.values.size(), 12u);
  EXPECT_DOUBLE_EQ(f.snapshot.values[5], 0.25);
  ASSERT_EQ(f.snapshot.trajectories.size(), 2u);
  EXPECT_EQ(f.snapshot.trajectories[0], (std::vector<Cell>{{0, 0}, {0, 1}}));
  EXPECT_EQ(f.snapshot.water[11], 0);
}

TEST(BuildFrame, UncertaintyIsStdOverTheScaleClippedToOne) {
  TinyEpisode e;
  FrameSource source(e.map, e.record, 0);
  source.uncertainty_scale = 0.19;
  const EpisodeFrame f = BuildFrame(source, {FrameLayer::kUncertainty, false}).take();
  EXPECT_DOUBLE_EQ(f.snapshot.values[0], 1.0);  // 0.38 / 0.19 = 2, clipped
  source.step = 2;                              // the last: the final std, 0.095 / 0.19
  EXPECT_NEAR(BuildFrame(source, {FrameLayer::kUncertainty, false}).value().snapshot.values[3], 0.5,
              1e-12);
}

TEST(BuildFrame, RedundancyCountsTheDiscsOverEachCell) {
  TinyEpisode e;
  FrameSource source(e.map, e.record, 2);  // agents at (0, 2) and (2, 0)
  source.influence_radius = 1;
  const EpisodeFrame f = BuildFrame(source, {FrameLayer::kRedundancy, false}).take();
  const std::vector<double>& v = f.snapshot.values;
  EXPECT_DOUBLE_EQ(v[0 * 4 + 2], 0.5);  // agent 0's own cell
  EXPECT_DOUBLE_EQ(v[1 * 4 + 2], 0.5);  // one below it
  EXPECT_DOUBLE_EQ(v[1 * 4 + 1], 0.0);  // diagonal: outside a radius-1 disc
  EXPECT_DOUBLE_EQ(v[1 * 4 + 0], 0.5);  // above agent 1
  EXPECT_DOUBLE_EQ(v[2 * 4 + 3], 0.0);
}

TEST(BuildFrame, AStepWithoutMapsBeforeTheLastIsRefusedAndFieldTitlesCountReadings) {
  TinyEpisode e;
  e.record.steps[1].mean.clear();
  const Result<EpisodeFrame> no_maps =
      BuildFrame(FrameSource(e.map, e.record, 1), {FrameLayer::kMean, false});
  ASSERT_FALSE(no_maps.ok());
  EXPECT_NE(no_maps.message().find("step 1 has no maps"), std::string::npos);
  const Result<EpisodeFrame> outside =
      BuildFrame(FrameSource(e.map, e.record, 3), {FrameLayer::kMean, false});
  ASSERT_FALSE(outside.ok());
  EXPECT_EQ(outside.status().code(), StatusCode::kNotFound);

  FrameSource field(e.map, e.record, 2);
  field.readings = 17;
  field.waypoints = {Cell{1, 1}, std::nullopt};
  const EpisodeFrame f = BuildFrame(field, {FrameLayer::kMean, true}).take();
  EXPECT_EQ(f.text.title, "tiny | lawnmower | step 2 | 17 readings");
  ASSERT_EQ(f.snapshot.waypoints.size(), 2u);
  EXPECT_EQ(*f.snapshot.waypoints[0], (Cell{1, 1}));
  EXPECT_FALSE(f.snapshot.waypoints[1].has_value());
}

TEST(BuildFrame, TheEpisodeFileAndTheTypedRecordDrawTheSameFrame) {
  TinyEpisode e;
  e.record.config.gp.uncertainty_scale = 0.19;
  e.record.config.fleet.influence_radius = 1;
  const nlohmann::json file = ToJson(e.record, e.map);
  for (const char* layer : {"mean,trajectories", "uncertainty", "redundancy", "truth"}) {
    const FrameRequest request = ParseFrameRequest(layer).take();
    FrameSource source(e.map, e.record, 2);
    source.uncertainty_scale = 0.19;
    source.influence_radius = 1;
    const EpisodeFrame typed = BuildFrame(source, request).take();
    const EpisodeFrame read = FrameFromEpisode(file, request, -1, "tiny.json").take();
    EXPECT_EQ(read.text.title, typed.text.title) << layer;
    ASSERT_EQ(read.snapshot.values.size(), typed.snapshot.values.size()) << layer;
    for (size_t i = 0; i < typed.snapshot.values.size(); ++i)
      EXPECT_NEAR(read.snapshot.values[i], typed.snapshot.values[i], 1e-6) << layer << " " << i;
    EXPECT_EQ(read.snapshot.trajectories, typed.snapshot.trajectories) << layer;
  }
}

}  // namespace
}  // namespace lakewatch
