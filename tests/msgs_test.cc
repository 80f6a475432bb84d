// The generated type support round-trips through CDR (no DDS participant involved).
#include <gtest/gtest.h>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "dronegamePubSubTypes.h"

namespace {

TEST(Msgs, TrajectoryRoundTripsThroughCdr) {
  dronegame::msg::Trajectory t;
  t.drone(7);
  t.seq(42);
  t.round(3);
  t.has_residual(true);
  t.residual(1e-4);
  for (int k = 0; k <= 50; ++k) {  // x, y, z of each point in turn
    t.p_world().push_back(k * 0.1);
    t.p_world().push_back(-k * 0.01);
    t.p_world().push_back(1.0);
  }
  dronegame::msg::TrajectoryPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&t)());
  ASSERT_TRUE(type.serialize(&t, &payload));
  dronegame::msg::Trajectory back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back.drone(), 7);
  EXPECT_EQ(back.seq(), 42u);
  ASSERT_EQ(back.p_world().size(), 3u * 51u);
  EXPECT_EQ(back.p_world()[3 * 50], 5.0);  // doubles cross bit for bit
  EXPECT_EQ(back.p_world()[3 * 50 + 1], -50 * 0.01);
  EXPECT_EQ(back.p_world(), t.p_world());
  EXPECT_EQ(back.residual(), 1e-4);
  EXPECT_TRUE(type.m_isGetKeyDefined);  // keyed on the drone id
}

TEST(Msgs, NegotiationCarriesNeighbourListsAndPredictions) {
  dronegame::msg::Negotiation r;
  r.seq(5);
  r.action(dronegame::msg::ACTION_ITERATE);
  dronegame::msg::NeighbourList n;
  n.drone(2);
  n.ids({1, 3});
  r.neighbours().push_back(n);
  dronegame::msg::Prediction p;
  p.drone(3);
  p.p_world().resize(3 * 51);
  r.predictions().push_back(p);
  dronegame::msg::NegotiationPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&r)());
  ASSERT_TRUE(type.serialize(&r, &payload));
  dronegame::msg::Negotiation back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  EXPECT_EQ(back.action(), dronegame::msg::ACTION_ITERATE);
  ASSERT_EQ(back.neighbours().size(), 1u);
  EXPECT_EQ(back.neighbours()[0].ids(), (std::vector<int32_t>{1, 3}));
  EXPECT_EQ(back.predictions()[0].p_world().size(), 3u * 51u);
  EXPECT_FALSE(type.m_isGetKeyDefined);
}

}  // namespace
