#include "engine/core/options.h"

#include <gtest/gtest.h>

namespace saccade {
namespace {

struct DemoOptions {
  int64_t window_us = 10000;      // accumulation window, microseconds
  double threshold = 0.15;        // contrast threshold, log intensity
  int min_events = 32;            // events per plane fit
  bool denoise = true;            // background-activity filter on
  std::string palette = "dark";   // display palette
  std::string label = "run";      // free text

  static const OptionFields<DemoOptions>& Fields() {
    static const auto f = OptionFields<DemoOptions>()
                              .add("window_us", &DemoOptions::window_us, "us", "accumulation window", 1, 1e9)
                              .add("threshold", &DemoOptions::threshold, "", "contrast threshold", 0.01, 2.0)
                              .add("min_events", &DemoOptions::min_events, "events", "events per fit", 3, 1000)
                              .add("denoise", &DemoOptions::denoise, "background-activity filter")
                              .add_choice("palette", &DemoOptions::palette, {"dark", "light", "coolwarm"}, "palette")
                              .add("label", &DemoOptions::label, "free text");
    return f;
  }
  Status Check() const {
    SACCADE_RETURN_IF_ERROR(Fields().CheckRanges(*this));
    if (min_events > window_us) return Status::InvalidArgument("min_events must not exceed window_us");
    return Status::Ok();
  }
};

TEST(OptionsTest, JsonRoundTripKeepsEveryField) {
  DemoOptions o;
  o.window_us = 33333;
  o.threshold = 0.2;
  o.min_events = 12;
  o.denoise = false;
  o.palette = "coolwarm";
  o.label = "ünïcode";
  const nlohmann::json j = OptionsToJson(o);
  EXPECT_EQ(j.size(), 6u);
  EXPECT_EQ(j["window_us"], 33333);
  auto back = OptionsFromJson<DemoOptions>(nlohmann::json::parse(j.dump()));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->window_us, 33333);
  EXPECT_DOUBLE_EQ(back->threshold, 0.2);
  EXPECT_EQ(back->min_events, 12);
  EXPECT_FALSE(back->denoise);
  EXPECT_EQ(back->palette, "coolwarm");
  EXPECT_EQ(back->label, "ünïcode");
}

TEST(OptionsTest, MissingKeysKeepDefaults) {
  auto o = OptionsFromJson<DemoOptions>(nlohmann::json::parse(R"({"threshold": 0.3})"));
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->window_us, 10000);
  EXPECT_DOUBLE_EQ(o->threshold, 0.3);
}

TEST(OptionsTest, CheckFailuresNameTheFieldAndValue) {
  DemoOptions o;
  EXPECT_TRUE(o.Check().ok());
  o.threshold = 5;
  Status st = o.Check();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("threshold"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("5"), std::string::npos) << st.message();

  o = DemoOptions();
  o.palette = "rainbow";
  st = o.Check();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("rainbow"), std::string::npos);
  EXPECT_NE(st.message().find("coolwarm"), std::string::npos);

  o = DemoOptions();
  o.window_us = 10;  // cross-field rule
  EXPECT_FALSE(o.Check().ok());
}

TEST(OptionsTest, FromJsonRejectsUnknownKeysWrongTypesAndBadRanges) {
  auto unknown = OptionsFromJson<DemoOptions>(nlohmann::json::parse(R"({"windw_us": 5})"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("windw_us"), std::string::npos);
  EXPECT_NE(unknown.status().message().find("window_us"), std::string::npos);  // lists the known ones

  auto type = OptionsFromJson<DemoOptions>(nlohmann::json::parse(R"({"denoise": "yes"})"));
  ASSERT_FALSE(type.ok());
  EXPECT_NE(type.status().message().find("denoise"), std::string::npos);

  auto frac = OptionsFromJson<DemoOptions>(nlohmann::json::parse(R"({"min_events": 3.5})"));
  ASSERT_FALSE(frac.ok());
  EXPECT_NE(frac.status().message().find("integer"), std::string::npos);

  auto range = OptionsFromJson<DemoOptions>(nlohmann::json::parse(R"({"window_us": 0})"));
  ASSERT_FALSE(range.ok());

  auto cross = OptionsFromJson<DemoOptions>(nlohmann::json::parse(R"({"window_us": 5, "min_events": 10})"));
  ASSERT_FALSE(cross.ok());
  EXPECT_NE(cross.status().message().find("min_events must not exceed"), std::string::npos);

  EXPECT_FALSE(OptionsFromJson<DemoOptions>(nlohmann::json::array()).ok());
}

TEST(OptionsTest, SetLeavesTheStructUnchangedOnError) {
  DemoOptions o;
  const auto& f = DemoOptions::Fields();
  const size_t i = static_cast<size_t>(f.find("threshold"));
  EXPECT_FALSE(f.set(&o, i, 9.0).ok());
  EXPECT_DOUBLE_EQ(o.threshold, 0.15);
  EXPECT_TRUE(f.set(&o, i, 0.5).ok());
  EXPECT_DOUBLE_EQ(o.threshold, 0.5);
  EXPECT_EQ(f.info(i).kind, OptionKind::kDouble);
  EXPECT_EQ(f.info(f.find("palette")).choices.size(), 3u);
  EXPECT_EQ(f.get(o, f.find("window_us")), 10000);
}

}  // namespace
}  // namespace saccade
