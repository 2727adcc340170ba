#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "exo/dds/convert.hpp"
#include "exo/dds/log_batch.hpp"
#include "exo/dds/participant.hpp"
#include "exo_msgsPubSubTypes.h"

namespace exo::dds {
namespace {

using SensorWriter = Writer<msg::SensorFrame, msg::SensorFramePubSubType>;
using SensorReader = Reader<msg::SensorFrame, msg::SensorFramePubSubType>;

// a domain and a topic name of this test process, so that parallel test processes do not cross
int test_domain() { return 100 + static_cast<int>(getpid() % 100); }
std::string test_topic() { return std::string(kSensorsTopic) + "_" + std::to_string(getpid()); }

controller::SensorFrame sample_frame(std::uint64_t k) {
  controller::SensorFrame f;
  f.sequence = k;
  f.time_s = 0.001 * static_cast<double>(k);
  f.accel_mps2 = Eigen::Vector3d(0.1, -0.2, 9.81);
  f.gyro_radps = Eigen::Vector3d(0.01, 0.02, -0.03 * static_cast<double>(k));
  for (int i = 0; i < controller::kJoints; ++i) {
    f.q_rad[i] = 0.1 * i + 1e-6 * static_cast<double>(k);
    f.qdot_radps[i] = -0.05 * i;
    f.tau_sensor_nm[i] = i % 3 == 0 ? std::numeric_limits<double>::quiet_NaN() : 1.5 * i;
    f.motor_current_a[i] = 0.25 * i;
  }
  f.foot_force_n = {330.5, 329.25};
  return f;
}

// bit-for-bit equality, NaN included
bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

void expect_same(const controller::SensorFrame& a, const controller::SensorFrame& b) {
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_TRUE(same(a.time_s, b.time_s));
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(same(a.accel_mps2[k], b.accel_mps2[k]));
    EXPECT_TRUE(same(a.gyro_radps[k], b.gyro_radps[k]));
  }
  for (int i = 0; i < controller::kJoints; ++i) {
    EXPECT_TRUE(same(a.q_rad[i], b.q_rad[i])) << i;
    EXPECT_TRUE(same(a.qdot_radps[i], b.qdot_radps[i])) << i;
    EXPECT_TRUE(same(a.tau_sensor_nm[i], b.tau_sensor_nm[i])) << i;
    EXPECT_TRUE(same(a.motor_current_a[i], b.motor_current_a[i])) << i;
  }
  EXPECT_TRUE(same(a.foot_force_n[0], b.foot_force_n[0]));
  EXPECT_TRUE(same(a.foot_force_n[1], b.foot_force_n[1]));
}

TEST(DdsConvert, SensorFrameSurvivesTheMessageAndItsCdrSerialisation) {
  const controller::SensorFrame in = sample_frame(42);
  msg::SensorFrame m;
  m.foot_cop_x_m({0.05, 0.06});
  to_msg(in, m);
  EXPECT_EQ(m.header().tick(), 42u);
  EXPECT_EQ(m.foot_cop_x_m()[1], 0.06);  // not the controller's: left as it was
  // through the generated CDR serialiser, as DDS sends it
  msg::SensorFramePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&m, &payload));
  msg::SensorFrame back;
  ASSERT_TRUE(type.deserialize(&payload, &back));
  controller::SensorFrame out;
  from_msg(back, out);
  expect_same(in, out);
}

TEST(DdsConvert, LoopTimingCarriesTheFiguresAndTheInputCounters) {
  LoopFigures f;
  f.period_us = 1003.5;
  f.jitter_us = 3.5;
  f.compute_us = 180.25;
  f.overruns = 4;
  f.publish_us = 61.75;
  SequenceGate g;
  for (const std::uint64_t k : {1u, 2u, 5u, 4u}) (void)g.admit(k);  // 3, 4 lost; 4 late
  msg::TickHeader h;
  h.tick(5);
  msg::LoopTiming m;
  to_msg(f, g, 3, 1, true, 2, h, m);
  EXPECT_EQ(m.header().tick(), 5u);
  EXPECT_EQ(m.period_us(), 1003.5);
  EXPECT_EQ(m.jitter_us(), 3.5);
  EXPECT_EQ(m.compute_us(), 180.25);
  EXPECT_EQ(m.publish_us(), 61.75);
  EXPECT_EQ(m.overruns(), 4u);
  EXPECT_EQ(m.input_tick(), 5u);
  EXPECT_EQ(m.inputs_missed(), 3u);
  EXPECT_EQ(m.inputs_lost(), 2u);
  EXPECT_EQ(m.inputs_stale(), 1u);
  EXPECT_EQ(m.inputs_invalid(), 1u);
  EXPECT_TRUE(m.watchdog_active());
  EXPECT_EQ(m.watchdog_trips(), 2u);
}

TEST(DdsConvert, CommandAndStatusCarryTheTickAndTheControllersValues) {
  controller::JointCommand c;
  controller::ControllerStatus s;
  for (int i = 0; i < controller::kJoints; ++i) {
    c.tau_command_nm[i] = 2.0 * i - 5.0;
    c.tau_desired_nm[i] = 2.0 * i - 4.0;
    c.current_command_a[i] = 0.4 * i;
    s.q_desired_rad[i] = 0.01 * i;
  }
  s.mode = controller::Mode::kRecoveryStep;
  s.reason = controller::Reason::kBalanceLoss;
  s.dcm_m = Eigen::Vector2d(0.12, -0.03);
  s.step_active = true;
  s.plan.swing_leg = controller::Leg::kLeft;
  s.plan.cop_target_m = Eigen::Vector2d(0.35, 0.1);
  s.plan.duration_s = 0.45;
  s.balance_mean_m = Eigen::Vector2d(0.004, -0.002);
  s.balance_covariance_m2 = Eigen::Vector3d(4e-5, 1e-6, 9e-5);
  msg::TickHeader h;
  h.tick(7);
  h.sim_time_s(0.007);
  msg::MotorCommand mc;
  to_msg(c, h, mc);
  msg::ControllerStatus ms;
  to_msg(s, c, h, 12.5, ms);
  EXPECT_EQ(mc.header().tick(), 7u);
  EXPECT_EQ(ms.header().tick(), 7u);
  for (int i = 0; i < controller::kJoints; ++i) {
    EXPECT_EQ(mc.mode()[i], msg::JOINT_TORQUE);
    EXPECT_EQ(mc.torque_nm()[i], c.tau_command_nm[i]);
    EXPECT_EQ(mc.current_a()[i], c.current_command_a[i]);
    EXPECT_EQ(ms.tau_desired_nm()[i], c.tau_desired_nm[i]);
    EXPECT_EQ(ms.q_desired_rad()[i], s.q_desired_rad[i]);
  }
  EXPECT_EQ(ms.mode(), static_cast<std::uint8_t>(controller::Mode::kRecoveryStep));
  EXPECT_EQ(ms.reason(), static_cast<std::uint8_t>(controller::Reason::kBalanceLoss));
  EXPECT_EQ(ms.dcm_m()[0], 0.12);
  EXPECT_TRUE(ms.step_active());
  EXPECT_EQ(ms.swing_leg(), 0);
  EXPECT_EQ(ms.cop_target_m()[1], 0.1);
  EXPECT_EQ(ms.tick_compute_us(), 12.5);
  // the balance-loss ellipse, for the monitor's top view, and back
  EXPECT_EQ(ms.balance_mean_m()[1], -0.002);
  EXPECT_EQ(ms.balance_covariance_m2()[0], 4e-5);
  EXPECT_EQ(ms.balance_covariance_m2()[1], 1e-6);
  EXPECT_EQ(ms.balance_covariance_m2()[2], 9e-5);
  controller::ControllerStatus back;
  from_msg(ms, back);
  EXPECT_EQ(back.balance_mean_m, s.balance_mean_m);
  EXPECT_EQ(back.balance_covariance_m2, s.balance_covariance_m2);
}

TEST(DdsDomain, ArgumentThenEnvironmentThenZero) {
  ::unsetenv("EXO_DDS_DOMAIN");
  EXPECT_EQ(resolve_domain(), 0);
  ::setenv("EXO_DDS_DOMAIN", "17", 1);
  EXPECT_EQ(resolve_domain(), 17);
  EXPECT_EQ(resolve_domain(3), 3);
  ::setenv("EXO_DDS_DOMAIN", "seventeen", 1);
  try {
    (void)resolve_domain();
    ADD_FAILURE() << "no error";
  } catch (const DdsError& e) {
    EXPECT_STREQ(e.what(),
                 "EXO_DDS_DOMAIN: value 'seventeen': expected a DDS domain id in [0, 232]");
  }
  ::setenv("EXO_DDS_DOMAIN", "233", 1);
  EXPECT_THROW((void)resolve_domain(), DdsError);
  EXPECT_THROW((void)resolve_domain(500), DdsError);
  ::unsetenv("EXO_DDS_DOMAIN");
}

std::string error_of(const std::string& qos_path) {
  try {
    Participant p(test_domain(), qos_path);
  } catch (const DdsError& e) {
    return e.what();
  }
  return "";
}

TEST(DdsParticipant, AMissingOrBrokenQosFileIsNamed) {
  EXPECT_EQ(error_of("/nonexistent/qos.xml"),
            "/nonexistent/qos.xml: cannot open the DDS QoS profiles file");
  const std::string broken = ::testing::TempDir() + "broken_qos.xml";
  {
    std::ofstream f(broken);
    f << "<dds><profiles><data_writer profile_name=\"w\"><qos><reliability><kind>SOMETIMES"
         "</kind></reliability></qos></data_writer></profiles></dds>\n";
  }
  EXPECT_EQ(error_of(broken), broken + ": not a valid Fast DDS XML profiles file");
}

TEST(DdsParticipant, EachTransportProfileCarriesSamples) {
  for (const Transport t : {Transport::kUdp, Transport::kShm}) {
    Participant a(test_domain(), default_qos_path(), t);
    Participant b(test_domain(), default_qos_path(), t);
    SensorWriter writer(a, test_topic(), Timing::kLockstep);
    SensorReader reader(b, test_topic(), Timing::kLockstep);
    ASSERT_TRUE(wait_matched(std::chrono::seconds(5), writer, reader));
    ASSERT_EQ(reader.matched(), 1);
    msg::SensorFrame m;
    to_msg(sample_frame(9), m);
    ASSERT_TRUE(writer.write(m));
    ASSERT_TRUE(reader.wait(std::chrono::seconds(2)));
    msg::SensorFrame in;
    ASSERT_TRUE(reader.take(in));
    EXPECT_EQ(in.header().tick(), 9u);
  }
}

// UDP sockets of this process whose receive buffer holds at least `bytes`
int udp_sockets_with_buffer(int bytes) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    const int fd = std::atoi(e.path().filename().c_str());
    int type = 0, size = 0;
    socklen_t len = sizeof type;
    if (getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) continue;
    len = sizeof size;
    if (getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &size, &len) == 0 && size >= bytes) ++n;
  }
  return n;
}

long sysctl_value(const char* path) {
  std::ifstream in(path);
  long v = 0;
  in >> v;
  return v;
}

// exo_record and exo_monitor receive with 4 MiB socket buffers (1.3 s of the loop's samples):
// a reliable recorder whose buffer overflows makes the loop's processes send again; both take
// the loop's logged topics from their real-time writers
TEST(DdsParticipant, TheRecorderAndTheMonitorReceiveIntoFourMebibytes) {
  // Linux caps a socket's buffer at net.core.rmem_max, silently (Fast DDS 2.9 goes on), and
  // reports twice what was set
  const long rmem_max = sysctl_value("/proc/sys/net/core/rmem_max");
  const long rmem_default = sysctl_value("/proc/sys/net/core/rmem_default");
  const long granted = std::min<long>(4L << 20, rmem_max);
  if (granted <= rmem_default)
    GTEST_SKIP() << "net.core.rmem_max " << rmem_max << " allows no buffer above the default "
                 << rmem_default << " (sysctl -w net.core.rmem_max=4194304)";
  const int big = static_cast<int>(2 * granted);
  const int before = udp_sockets_with_buffer(big);
  Participant loop(test_domain(), default_qos_path());
  EXPECT_EQ(udp_sockets_with_buffer(big), before);  // the loop's own: the default buffer
  Participant recorder(test_domain(), default_qos_path(), Transport::kRecorder);
  const int with_recorder = udp_sockets_with_buffer(big);
  EXPECT_GT(with_recorder, before);
  Participant monitor(test_domain(), default_qos_path(), Transport::kMonitor);
  EXPECT_GT(udp_sockets_with_buffer(big), with_recorder);
  using TimingWriter = Writer<msg::LoopTiming, msg::LoopTimingPubSubType>;
  using TimingReader = Reader<msg::LoopTiming, msg::LoopTimingPubSubType>;
  TimingWriter writer(loop, test_topic(), Timing::kRecordRealtime);
  TimingReader logged(recorder, test_topic(), Timing::kRecordLockstep);
  TimingReader watched(monitor, test_topic(), Timing::kMonitor);
  ASSERT_TRUE(wait_matched(std::chrono::seconds(5), logged, watched));
  ASSERT_TRUE(wait_matched_peers(std::chrono::seconds(5), 2, writer));
  msg::LoopTiming m;
  m.publish_us(42.5);
  ASSERT_TRUE(writer.write(m));
  for (TimingReader* r : {&logged, &watched}) {
    ASSERT_TRUE(r->wait(std::chrono::seconds(2)));
    msg::LoopTiming in;
    ASSERT_TRUE(r->take(in));
    EXPECT_EQ(in.publish_us(), 42.5);
  }
}

// Two participants of one domain over the loopback: every lockstep sample arrives, in order,
// bit for bit; a participant of another domain sees none of them.
TEST(DdsParticipant, LockstepSamplesArriveInOrderAndDomainsDoNotCross) {
  const int domain = test_domain();
  Participant a(domain);
  Participant b(domain);
  Participant other(domain + 1);
  SensorWriter writer(a, test_topic(), Timing::kLockstep);
  SensorReader reader(b, test_topic(), Timing::kLockstep);
  SensorReader stranger(other, test_topic(), Timing::kLockstep);
  ASSERT_TRUE(wait_matched(std::chrono::seconds(5), writer, reader));
  ASSERT_EQ(writer.matched(), 1);
  ASSERT_EQ(reader.matched(), 1);
  constexpr std::uint64_t kSamples = 200;
  msg::SensorFrame m;
  controller::SensorFrame got;
  std::uint64_t received = 0;
  for (std::uint64_t k = 1; k <= kSamples; ++k) {
    to_msg(sample_frame(k), m);
    ASSERT_TRUE(writer.write(m)) << k;
    // lockstep: the next tick only after this one arrived
    ASSERT_TRUE(reader.wait(std::chrono::seconds(2))) << k;
    msg::SensorFrame in;
    ASSERT_TRUE(reader.take(in));
    from_msg(in, got);
    ASSERT_EQ(got.sequence, k);
    expect_same(sample_frame(k), got);
    ++received;
  }
  EXPECT_EQ(received, kSamples);
  msg::SensorFrame none;
  EXPECT_EQ(stranger.matched(), 0);
  EXPECT_FALSE(stranger.take(none));
}

// sim/truth_log's batches: 25 ticks a sample, nothing written before a batch is full, the rest at
// flush(), every tick once and in order (what exo_record pairs with the statuses)
TEST(DdsLogBatches, ComeFullInOrderAndTheRestAtFlush) {
  const int domain = test_domain();
  Participant a(domain);
  Participant b(domain);
  const std::string topic = std::string(kTruthLogTopic) + "_" + std::to_string(getpid());
  BatchWriter<msg::SimTruthBatch, msg::SimTruth, msg::SimTruthBatchPubSubType> writer(
      a, topic, Timing::kLogBatchLockstep);
  Reader<msg::SimTruthBatch, msg::SimTruthBatchPubSubType> reader(b, topic,
                                                                  Timing::kLogBatchLockstep);
  for (int i = 0; i < 500 && (writer.matched() == 0 || reader.matched() == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(writer.matched(), 1);
  static_assert(decltype(writer)::capacity() == msg::LOG_BATCH_TICKS);
  msg::SimTruth t;
  const auto batch = std::make_unique<msg::SimTruthBatch>();
  for (std::uint64_t k = 1; k < msg::LOG_BATCH_TICKS; ++k) {
    t.header().tick(k);
    t.com_m()[0] = 0.001 * static_cast<double>(k);
    writer.add(t);
  }
  EXPECT_FALSE(reader.wait(std::chrono::milliseconds(200))) << "a batch written before it was full";
  std::vector<std::uint16_t> counts;
  std::vector<std::uint64_t> ticks;
  const auto take_all = [&] {
    while (reader.take(*batch)) {
      counts.push_back(batch->count());
      for (std::size_t i = 0; i < batch->count(); ++i) {
        ticks.push_back(batch->samples()[i].header().tick());
        EXPECT_DOUBLE_EQ(batch->samples()[i].com_m()[0], 0.001 * static_cast<double>(ticks.back()));
      }
    }
  };
  for (std::uint64_t k = msg::LOG_BATCH_TICKS; k <= 60; ++k) {
    t.header().tick(k);
    t.com_m()[0] = 0.001 * static_cast<double>(k);
    writer.add(t);
  }
  ASSERT_TRUE(reader.wait(std::chrono::seconds(2)));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // both batches, from the thread
  take_all();
  EXPECT_EQ(counts, (std::vector<std::uint16_t>{25, 25}));
  writer.flush();
  writer.flush();  // nothing open: nothing more written
  ASSERT_TRUE(writer.drain(std::chrono::seconds(2)));
  take_all();
  EXPECT_EQ(counts, (std::vector<std::uint16_t>{25, 25, 10}));
  ASSERT_EQ(ticks.size(), 60U);
  for (std::size_t i = 0; i < ticks.size(); ++i) EXPECT_EQ(ticks[i], i + 1);
}

}  // namespace
}  // namespace exo::dds
