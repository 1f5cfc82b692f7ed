// Telemetry payloads: round trips and every typed refusal (docs/telemetry.md).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "memsnav/io/telemetry.hpp"

namespace tel = memsnav::io::telemetry;
using nlohmann::json;

namespace {

tel::StateMessage sample_state() {
  tel::StateMessage m;
  m.unit = "E1-alpha";
  m.seq = 42;
  m.t_ns = 12'345'678'901;
  m.wall_ns = 1'766'000'000'000'000'000;
  m.p_nb_n[0] = 3.25;
  m.p_nb_n[1] = -1.5;
  m.v_nb_n[0] = 0.75;
  m.heading_deg = 271.5;
  m.cov_xy_m2[0] = 4.0;
  m.cov_xy_m2[1] = 0.0;
  m.cov_xy_m2[2] = 1.0;
  m.still = true;
  m.battery_frac = 0.8;
  m.navigator = "planar-ekf";
  return m;
}

tel::Reject state_reason(const json& j, const std::string& unit = "E1-alpha") {
  return tel::decode_state(j.dump(), unit).reason;
}

}  // namespace

TEST(Telemetry, TopicLayout) {
  EXPECT_EQ(tel::topic("fire7", "E1", tel::Channel::state), "memsnav/v1/fire7/E1/state");
  EXPECT_EQ(tel::incident_filter("fire7"), "memsnav/v1/fire7/+/+");
  const auto t = tel::parse_topic("memsnav/v1/fire7/E1/status");
  ASSERT_TRUE(t);
  EXPECT_EQ(t->incident, "fire7");
  EXPECT_EQ(t->unit, "E1");
  EXPECT_EQ(t->channel, tel::Channel::status);
  EXPECT_FALSE(tel::parse_topic("memsnav/v2/fire7/E1/state"));
  EXPECT_FALSE(tel::parse_topic("memsnav/v1/fire7/E1/state/x"));
  EXPECT_FALSE(tel::parse_topic("memsnav/v1/fire7/E1/gps"));
  EXPECT_FALSE(tel::parse_topic("memsnav/v1/fire7//state"));
  EXPECT_THROW(tel::topic("fire7", "a/b", tel::Channel::state), std::invalid_argument);
  EXPECT_THROW(tel::topic("fire7", "+", tel::Channel::state), std::invalid_argument);
  EXPECT_FALSE(tel::valid_name(std::string(tel::kMaxNameLength + 1, 'a')));
  EXPECT_TRUE(tel::valid_name(std::string(tel::kMaxNameLength, 'a')));
}

TEST(Telemetry, StateRoundTrip) {
  const auto m = sample_state();
  const std::string s = tel::encode(m);
  EXPECT_LT(s.size(), 600u);
  const auto d = tel::decode_state(s, m.unit);
  ASSERT_TRUE(d) << tel::reject_name(d.reason) << " " << d.detail;
  EXPECT_EQ(d.value->seq, m.seq);
  EXPECT_EQ(d.value->t_ns, m.t_ns);
  EXPECT_EQ(d.value->wall_ns, m.wall_ns);
  EXPECT_DOUBLE_EQ(d.value->p_nb_n[0], 3.25);
  EXPECT_DOUBLE_EQ(d.value->p_nb_n[1], -1.5);
  EXPECT_DOUBLE_EQ(d.value->heading_deg, 271.5);
  EXPECT_TRUE(d.value->still);
  EXPECT_EQ(d.value->navigator, "planar-ekf");
  ASSERT_TRUE(d.value->battery_frac);
  EXPECT_DOUBLE_EQ(*d.value->battery_frac, 0.8);
  EXPECT_FALSE(d.value->link_dbm);
  const json j = json::parse(s);
  EXPECT_DOUBLE_EQ(j["ellipse"]["a_m"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["ellipse"]["b_m"].get<double>(), 1.0);
}

TEST(Telemetry, EllipseOrientationClockwise) {
  // Variance along the n-frame diagonal x = y (45 deg clockwise from x seen from above).
  const auto e = tel::ellipse_1sigma(2.5, 1.5, 2.5);
  EXPECT_NEAR(e.a_m, 2.0, 1e-12);
  EXPECT_NEAR(e.b_m, 1.0, 1e-12);
  EXPECT_NEAR(e.angle_deg, 45.0, 1e-9);
  EXPECT_NEAR(tel::ellipse_1sigma(1.0, 0.0, 9.0).angle_deg, 90.0, 1e-9);
  EXPECT_THROW(tel::ellipse_1sigma(1.0, 5.0, 1.0), std::invalid_argument);
  EXPECT_THROW(tel::ellipse_1sigma(std::nan(""), 0.0, 1.0), std::invalid_argument);
}

TEST(Telemetry, EventAndStatusRoundTrip) {
  tel::EventMessage e;
  e.unit = "E2";
  e.seq = 7;
  e.t_ns = 5;
  e.kind = "alarm";
  e.detail = {{"alarm", "man_down"}, {"active", true}};
  const auto de = tel::decode_event(tel::encode(e), "E2");
  ASSERT_TRUE(de);
  EXPECT_EQ(de.value->kind, "alarm");
  EXPECT_EQ(de.value->detail["alarm"], "man_down");
  tel::StatusMessage st{"E2", false, 0, "will", {}};
  const auto ds = tel::decode_status(tel::encode(st), "E2");
  ASSERT_TRUE(ds);
  EXPECT_FALSE(ds.value->online);
  EXPECT_EQ(ds.value->reason, "will");
  e.kind = "explode";
  EXPECT_THROW(tel::encode(e), std::invalid_argument);
}

TEST(Telemetry, EncodeRefusesWhatDecodeWouldRefuse) {
  auto m = sample_state();
  m.p_nb_n[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(tel::encode(m), std::invalid_argument);
  m = sample_state();
  m.seq = 0;
  EXPECT_THROW(tel::encode(m), std::invalid_argument);
  m = sample_state();
  m.battery_frac = 1.5;
  EXPECT_THROW(tel::encode(m), std::invalid_argument);
}

TEST(Telemetry, TypedRejections) {
  const json good = json::parse(tel::encode(sample_state()));
  EXPECT_EQ(state_reason(good), tel::Reject::none);
  EXPECT_EQ(tel::decode_state("{not json", "E1-alpha").reason, tel::Reject::malformed);
  EXPECT_EQ(tel::decode_state("[1,2]", "E1-alpha").reason, tel::Reject::malformed);
  EXPECT_EQ(tel::decode_state("", "E1-alpha").reason, tel::Reject::malformed);
  EXPECT_EQ(tel::decode_state("{\"schema\":1,\"p\":NaN}", "E1-alpha").reason, tel::Reject::malformed);
  auto j = good;
  j["schema"] = 2;
  EXPECT_EQ(state_reason(j), tel::Reject::wrong_schema);
  j.erase("schema");
  EXPECT_EQ(state_reason(j), tel::Reject::wrong_schema);
  j = good;
  j.erase("seq");
  EXPECT_EQ(state_reason(j), tel::Reject::missing_field);
  j = good;
  j.erase("still");
  const auto d = tel::decode_state(j.dump(), "E1-alpha");
  EXPECT_EQ(d.reason, tel::Reject::missing_field);
  EXPECT_EQ(d.detail, "still");
  j = good;
  j["p_nb_n"][1] = nullptr;  // what a NaN becomes in most JSON writers
  EXPECT_EQ(state_reason(j), tel::Reject::not_finite);
  j = good;
  j["heading_deg"] = "north";
  EXPECT_EQ(state_reason(j), tel::Reject::bad_type);
  j = good;
  j["seq"] = -3;
  EXPECT_EQ(state_reason(j), tel::Reject::bad_value);
  j = good;
  j["seq"] = 1.5;
  EXPECT_EQ(state_reason(j), tel::Reject::bad_type);
  j = good;
  j["cov_xy_m2"] = {-1.0, 0.0, 1.0};
  EXPECT_EQ(state_reason(j), tel::Reject::bad_value);
  j = good;
  j["p_nb_n"] = {1.0, 2.0};
  EXPECT_EQ(state_reason(j), tel::Reject::bad_type);
  EXPECT_EQ(state_reason(good, "E9"), tel::Reject::unit_mismatch);
  j = good;
  j["pad"] = std::string(tel::kMaxPayloadBytes, 'x');
  EXPECT_EQ(state_reason(j), tel::Reject::oversize);
  j = good;
  j["future_optional_key"] = 1;  // forward compatible within schema 1
  EXPECT_EQ(state_reason(j), tel::Reject::none);
}

TEST(Telemetry, DecodeByTopic) {
  const std::string s = tel::encode(sample_state());
  auto in = tel::decode("memsnav/v1/fire7/E1-alpha/state", s, "fire7");
  EXPECT_EQ(in.reason, tel::Reject::none);
  EXPECT_TRUE(in.state);
  in = tel::decode("memsnav/v1/other/E1-alpha/state", s, "fire7");
  EXPECT_EQ(in.reason, tel::Reject::bad_topic);
  in = tel::decode("memsnav/v1/fire7/E2/state", s, "fire7");
  EXPECT_EQ(in.reason, tel::Reject::unit_mismatch);
  EXPECT_EQ(in.unit_hint, "E2");
  in = tel::decode("memsnav/v1/fire7/E1-alpha/event", s, "fire7");
  EXPECT_EQ(in.reason, tel::Reject::missing_field);  // a state payload on the event channel
  EXPECT_EQ(tel::reject_name(tel::Reject::unit_mismatch), "unit_mismatch");
}
