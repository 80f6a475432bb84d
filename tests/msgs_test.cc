// The generated type support round-trips through CDR (no DDS participant involved).
#include <gtest/gtest.h>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "dronegamePubSubTypes.h"

namespace {

TEST(Msgs, TrajectoryRoundTripsThroughCdr) {
  dronegame::msg::Trajectory t;
  t.drone(7);
  t.seq(42);
  t.stamp_s(4.2);
  t.round(3);
  t.residual(1e-4);
  t.step_s(0.1);
  for (int k = 0; k <= 50; ++k) {
    dronegame::msg::Vec3 p;
    p.x(k * 0.1);
    p.y(-k * 0.01);
    p.z(1.0);
    t.p_world().push_back(p);
  }
  dronegame::msg::TrajectoryPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&t)());
  ASSERT_TRUE(type.serialize(&t, &payload));
  dronegame::msg::Trajectory back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back.drone(), 7);
  EXPECT_EQ(back.seq(), 42u);
  ASSERT_EQ(back.p_world().size(), 51u);
  EXPECT_DOUBLE_EQ(back.p_world()[50].x(), 5.0);
  EXPECT_TRUE(type.m_isGetKeyDefined);  // keyed on the drone id
}

}  // namespace
