#include "rl/policy_average.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "rl/ddqn_learner.h"
#include "test_maps.h"

namespace lakewatch {
namespace {

namespace fs = std::filesystem;

struct Folder {
  fs::path dir = fs::temp_directory_path() / ("lw-average-" + std::to_string(::getpid()));
  Folder() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Folder() { fs::remove_all(dir); }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

// A fresh network (its initial weights drawn from `seed`) saved as a policy at `path`.
std::vector<float> SavedNetwork(const std::string& architecture, uint64_t seed, const GridMap& map,
                                const std::string& path) {
  LearnerConfig config;
  config.network.architecture = architecture;
  config.network.rows = map.rows();
  config.network.cols = map.cols();
  config.seed = seed;
  std::unique_ptr<DdqnLearner> learner = DdqnLearner::Create(config, map).take();
  EXPECT_TRUE(learner->Save(path, /*training_state=*/false).ok());
  return learner->FlatParameters();
}

TEST(AveragePolicies, EachWeightIsTheMeanOfTheInputs) {
  Folder folder;
  const GridMap map = testing::OpenLake(20, 20);
  const std::vector<float> a = SavedNetwork("foveated", 1, map, folder / "a.pt");
  const std::vector<float> b = SavedNetwork("foveated", 2, map, folder / "b.pt");
  const std::vector<float> c = SavedNetwork("foveated", 3, map, folder / "c.pt");
  ASSERT_NE(a, b);
  Result<AveragedPolicy> averaged =
      AveragePolicies({folder / "a.pt", folder / "b.pt", folder / "c.pt"}, folder / "avg.pt");
  ASSERT_TRUE(averaged.ok()) << averaged.message();
  EXPECT_EQ(averaged.value().networks, 3);
  EXPECT_EQ(averaged.value().parameters, static_cast<int64_t>(a.size()));
  EXPECT_GT(averaged.value().largest_mean_distance, 0.0);

  // The written file is a policy like any other, on a map of another size too.
  Result<std::unique_ptr<DdqnLearner>> loaded =
      DdqnLearner::FromPolicyFile(folder / "avg.pt", testing::OpenLake(31, 17));
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  const std::vector<float> mean = loaded.value()->FlatParameters();
  ASSERT_EQ(mean.size(), a.size());
  for (size_t i = 0; i < mean.size(); i += 997)
    EXPECT_NEAR(mean[i], (static_cast<double>(a[i]) + b[i] + c[i]) / 3.0, 1e-6) << "weight " << i;
}

TEST(AveragePolicies, CopiesOfOneNetworkAverageToThatNetwork) {
  Folder folder;
  const GridMap map = testing::OpenLake(16, 16);
  const std::vector<float> a = SavedNetwork("egocentric", 5, map, folder / "a.pt");
  fs::copy_file(folder / "a.pt", folder / "copy.pt");
  Result<AveragedPolicy> averaged =
      AveragePolicies({folder / "a.pt", folder / "copy.pt"}, folder / "avg.pt");
  ASSERT_TRUE(averaged.ok()) << averaged.message();
  EXPECT_EQ(averaged.value().largest_mean_distance, 0.0);
  EXPECT_EQ(DdqnLearner::FromPolicyFile(folder / "avg.pt", map).take()->FlatParameters(), a);
}

TEST(AveragePolicies, RefusesWhatCannotBeAveragedAndWritesNothing) {
  Folder folder;
  const GridMap map = testing::OpenLake(16, 16);
  SavedNetwork("foveated", 1, map, folder / "foveated.pt");
  SavedNetwork("egocentric", 1, map, folder / "egocentric.pt");
  SavedNetwork("egocentric", 1, testing::OpenLake(16, 18), folder / "wider.pt");

  Result<AveragedPolicy> one = AveragePolicies({folder / "foveated.pt"}, folder / "out.pt");
  ASSERT_FALSE(one.ok());
  EXPECT_NE(one.message().find("at least two"), std::string::npos) << one.message();

  Result<AveragedPolicy> mixed =
      AveragePolicies({folder / "foveated.pt", folder / "egocentric.pt"}, folder / "out.pt");
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.message().find(folder / "egocentric.pt"), std::string::npos) << mixed.message();
  EXPECT_NE(mixed.message().find("one architecture"), std::string::npos) << mixed.message();

  Result<AveragedPolicy> sizes =
      AveragePolicies({folder / "egocentric.pt", folder / "wider.pt"}, folder / "out.pt");
  ASSERT_FALSE(sizes.ok());
  EXPECT_NE(sizes.message().find(folder / "wider.pt"), std::string::npos) << sizes.message();

  // The network beside a copy of itself whose run's config.json is `record`: refused.
  auto beside_a_copy_with = [&](const std::string& name, const std::string& record) {
    fs::create_directories(folder.dir / name);
    std::ofstream(folder / (name + "/config.json")) << record;
    fs::copy_file(folder / "foveated.pt", folder / (name + "/foveated.pt"));
    return AveragePolicies({folder / "foveated.pt", folder / (name + "/foveated.pt")},
                           folder / "out.pt");
  };
  Result<AveragedPolicy> channels = beside_a_copy_with(
      "sigma", R"({"environment": {"observation": {"channel": "uncertainty"}}})");
  ASSERT_FALSE(channels.ok());
  EXPECT_NE(channels.message().find("observation channel"), std::string::npos)
      << channels.message();
  // Trained through the eight views of the grid, beside one with no record (one view).
  Result<AveragedPolicy> views = beside_a_copy_with("views", R"({"grid_views": 8})");
  ASSERT_FALSE(views.ok());
  EXPECT_NE(views.message().find("through 8 views of the grid"), std::string::npos)
      << views.message();

  Result<AveragedPolicy> missing =
      AveragePolicies({folder / "foveated.pt", folder / "nope.pt"}, folder / "out.pt");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("nope.pt"), std::string::npos) << missing.message();
  EXPECT_FALSE(fs::exists(folder / "out.pt"));
}

}  // namespace
}  // namespace lakewatch
