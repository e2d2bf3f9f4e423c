// NetworkConfig and LossConfig (svr/cil/network_config.h): CIL's values as defaults, every
// key read, out-of-range values and unknown norms rejected with file and key; the layer sizes
// and parameter counts of the full and the reduced network.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "svr/base/config.h"
#include "svr/cil/network_config.h"

namespace svr::cil {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

ConfigNode Yaml(const std::string& yaml) { return ConfigNode::FromString(yaml, "train.yaml"); }

TEST(NetworkConfig, DefaultsAreCils) {
  const NetworkConfig config;
  EXPECT_DOUBLE_EQ(config.width_multiplier, 1.0);
  // CIL's dropout vector as keep probabilities: conv 1.0, image FC 0.7, speed FC 0.5, join
  // 0.5, branch 0.5 then 1.0.
  EXPECT_DOUBLE_EQ(config.conv_dropout, 0.0);
  EXPECT_DOUBLE_EQ(config.image_fc_dropout, 0.3);
  EXPECT_DOUBLE_EQ(config.speed_fc_dropout, 0.5);
  EXPECT_DOUBLE_EQ(config.join_fc_dropout, 0.5);
  EXPECT_DOUBLE_EQ(config.branch_fc1_dropout, 0.5);
  EXPECT_DOUBLE_EQ(config.branch_fc2_dropout, 0.0);
  EXPECT_NO_THROW(config.Validate());
}

TEST(NetworkConfig, ReadsEveryKey) {
  const ConfigNode root = Yaml(R"(
width_multiplier: 0.25
conv_dropout: 0.1
image_fc_dropout: 0.2
speed_fc_dropout: 0.3
join_fc_dropout: 0.4
branch_fc1_dropout: 0.6
branch_fc2_dropout: 0.7
speed_scale_mps: 2.5
)");
  const NetworkConfig config = NetworkConfig::FromConfig(root);
  EXPECT_NO_THROW(root.RejectUnknownKeys());
  EXPECT_DOUBLE_EQ(config.width_multiplier, 0.25);
  EXPECT_DOUBLE_EQ(config.conv_dropout, 0.1);
  EXPECT_DOUBLE_EQ(config.image_fc_dropout, 0.2);
  EXPECT_DOUBLE_EQ(config.speed_fc_dropout, 0.3);
  EXPECT_DOUBLE_EQ(config.join_fc_dropout, 0.4);
  EXPECT_DOUBLE_EQ(config.branch_fc1_dropout, 0.6);
  EXPECT_DOUBLE_EQ(config.branch_fc2_dropout, 0.7);
  EXPECT_DOUBLE_EQ(config.speed_scale_mps, 2.5);
}

TEST(NetworkConfig, RejectsOutOfRangeValuesNamingTheKey) {
  EXPECT_THAT([] { NetworkConfig::FromConfig(Yaml("width_multiplier: 0")); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("train.yaml"), HasSubstr("width_multiplier"))));
  EXPECT_THAT([] { NetworkConfig::FromConfig(Yaml("image_fc_dropout: 1.0")); },
              ThrowsMessage<ConfigError>(HasSubstr("image_fc_dropout")));
  EXPECT_THAT([] { NetworkConfig::FromConfig(Yaml("speed_scale_mps: -1")); },
              ThrowsMessage<ConfigError>(HasSubstr("speed_scale_mps")));
}

TEST(NetworkConfig, ValidateNamesTheField) {
  NetworkConfig config;
  config.width_multiplier = 0;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("width_multiplier = 0")));
  config = NetworkConfig{};
  config.join_fc_dropout = 1.0;
  EXPECT_THAT([&] { config.Validate(); }, ThrowsMessage<std::invalid_argument>(HasSubstr("join_fc_dropout = 1")));
}

TEST(LossConfig, DefaultsAreCils) {
  const LossConfig config;
  EXPECT_EQ(config.norm, LossNorm::kL2);
  EXPECT_DOUBLE_EQ(config.steer_weight, 0.5);
  EXPECT_DOUBLE_EQ(config.throttle_weight, 0.45);
  EXPECT_DOUBLE_EQ(config.brake_weight, 0.05);
  EXPECT_DOUBLE_EQ(config.branch_weight, 0.95);
  EXPECT_DOUBLE_EQ(config.speed_weight, 0.05);
  EXPECT_NO_THROW(config.Validate());
}

TEST(LossConfig, ReadsEveryKey) {
  const LossConfig config = LossConfig::FromConfig(Yaml(R"(
norm: l1
steer_weight: 1
throttle_weight: 2
brake_weight: 3
branch_weight: 4
speed_weight: 0
)"));
  EXPECT_EQ(config.norm, LossNorm::kL1);
  EXPECT_DOUBLE_EQ(config.steer_weight, 1);
  EXPECT_DOUBLE_EQ(config.throttle_weight, 2);
  EXPECT_DOUBLE_EQ(config.brake_weight, 3);
  EXPECT_DOUBLE_EQ(config.branch_weight, 4);
  EXPECT_DOUBLE_EQ(config.speed_weight, 0);
}

TEST(LossConfig, RejectsUnknownNormsAndNegativeOrVanishingWeights) {
  EXPECT_THAT([] { LossConfig::FromConfig(Yaml("norm: huber")); },
              ThrowsMessage<ConfigError>(AllOf(HasSubstr("norm"), HasSubstr("'huber'"), HasSubstr("l2 or l1"))));
  EXPECT_THAT([] { LossConfig::FromConfig(Yaml("brake_weight: -0.1")); },
              ThrowsMessage<ConfigError>(HasSubstr("brake_weight")));
  EXPECT_THAT([] { LossConfig::FromConfig(Yaml("steer_weight: 0\nthrottle_weight: 0\nbrake_weight: 0")); },
              ThrowsMessage<ConfigError>(HasSubstr("all 0")));
  EXPECT_THAT([] { LossConfig::FromConfig(Yaml("branch_weight: 0\nspeed_weight: 0")); },
              ThrowsMessage<ConfigError>(HasSubstr("both 0")));
}

TEST(LayerSizes, FullNetworkIsCils) {
  const LayerSizes sizes = LayerSizesOf(NetworkConfig{});
  EXPECT_THAT(sizes.conv_channels, ElementsAre(32, 32, 64, 64, 128, 128, 256, 256));
  // 88 x 200 through VALID convolutions: 42x98, 40x96, 19x47, 17x45, 8x22, 6x20, 4x18, 2x16.
  EXPECT_EQ(sizes.conv_out_height, 2);
  EXPECT_EQ(sizes.conv_out_width, 16);
  EXPECT_EQ(sizes.flattened, 256 * 2 * 16);
  EXPECT_EQ(sizes.image_fc, 512);
  EXPECT_EQ(sizes.speed_fc, 128);
  EXPECT_EQ(sizes.join_fc, 512);
  EXPECT_EQ(sizes.branch_fc, 256);
}

TEST(LayerSizes, ReducedNetworkScalesEveryWidth) {
  NetworkConfig config;
  config.width_multiplier = 0.25;
  const LayerSizes sizes = LayerSizesOf(config);
  EXPECT_THAT(sizes.conv_channels, ElementsAre(8, 8, 16, 16, 32, 32, 64, 64));
  EXPECT_EQ(sizes.flattened, 64 * 2 * 16);
  EXPECT_EQ(sizes.image_fc, 128);
  EXPECT_EQ(sizes.speed_fc, 32);
  EXPECT_EQ(sizes.join_fc, 128);
  EXPECT_EQ(sizes.branch_fc, 64);
}

TEST(ScaledWidth, RoundsToNearestAndKeepsAtLeastOne) {
  EXPECT_EQ(ScaledWidth(32, 0.1), 3);   // 3.2
  EXPECT_EQ(ScaledWidth(32, 0.11), 4);  // 3.52
  EXPECT_EQ(ScaledWidth(32, 0.01), 1);  // 0.32, but a layer needs a channel
}

TEST(ParameterCount, OfTheFullAndTheReducedNetwork) {
  // Full: convs 2432 + 9248 + 18496 + 36928 + 73856 + 147584 + 295168 + 590080 = 1173792,
  // batch norms 2 x 960 = 1920; image FCs 8192*512+512 + 512*512+512 = 4457472; speed FCs
  // 256 + 16512 = 16768; join 640*512+512 = 328192; four command branches of
  // 131328 + 65792 + 771 = 197891 each = 791564; speed branch 131328 + 65792 + 257 = 197377.
  EXPECT_EQ(ParameterCount(NetworkConfig{}), 1173792 + 1920 + 4457472 + 16768 + 328192 + 791564 + 197377);
  EXPECT_EQ(ParameterCount(NetworkConfig{}), 6967085);
  NetworkConfig reduced;
  reduced.width_multiplier = 0.25;
  EXPECT_EQ(ParameterCount(reduced), 437909);
}

}  // namespace
}  // namespace svr::cil
