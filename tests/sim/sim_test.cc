#include <gtest/gtest.h>

#include "knobs.h"
#include "scenario.h"

namespace orchard::sim {
namespace {

TEST(KnobsTest, ScenariosValidate) {
  for (const std::string& name : ScenarioNames()) {
    const absl::StatusOr<SimKnobs> knobs = ScenarioKnobs(name);
    ASSERT_TRUE(knobs.ok());
    EXPECT_TRUE(knobs->Validate().ok()) << name;
  }
}

}  // namespace
}  // namespace orchard::sim
