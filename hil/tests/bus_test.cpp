// hil/tests/bus_test.cpp: the user-space buses (in-process hub, loopback UDP tunnel), filters,
// error frames, and the candump log format.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <thread>

#include "exo/hil/can_bus.hpp"
#include "exo/hil/candump.hpp"
#include "exo/hil/canopen.hpp"

namespace exo::hil {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;

TEST(UserBus, EveryOtherEndpointGetsTheFrameNotTheSender) {
  auto hub = std::make_shared<UserBusHub>();
  UserBus a(hub, "can0"), b(hub, "can0"), c(hub, "can0");
  ASSERT_TRUE(a.send(make_frame(0x181, {1, 2, 3})));
  can_frame f{};
  ASSERT_TRUE(b.receive(f, microseconds(0)));
  EXPECT_EQ(f.can_id, 0x181u);
  EXPECT_EQ(f.can_dlc, 3);
  EXPECT_EQ(f.data[2], 3);
  ASSERT_TRUE(c.receive(f, microseconds(0)));
  EXPECT_FALSE(a.receive(f, microseconds(0)));
  EXPECT_EQ(a.counters().sent, 1u);
  EXPECT_EQ(b.counters().received, 1u);
}

TEST(UserBus, FiltersAsCanRawFilter) {
  auto hub = std::make_shared<UserBusHub>();
  UserBus a(hub, "can0"), b(hub, "can0");
  const std::array<can_filter, 1> only_node_5{{{0x005, 0x07F}}};
  b.set_filters(only_node_5);
  (void)a.send(make_frame(0x185, {}));
  (void)a.send(make_frame(0x186, {}));
  (void)a.send(make_frame(0x705, {0}));
  can_frame f{};
  ASSERT_TRUE(b.receive(f, microseconds(0)));
  EXPECT_EQ(f.can_id, 0x185u);
  ASSERT_TRUE(b.receive(f, microseconds(0)));
  EXPECT_EQ(f.can_id, 0x705u);
  EXPECT_FALSE(b.receive(f, microseconds(0)));
}

TEST(UserBus, ReceiveWaitsForAFrameFromAnotherThread) {
  auto hub = std::make_shared<UserBusHub>();
  UserBus a(hub, "can0"), b(hub, "can0");
  std::thread t([&] {
    std::this_thread::sleep_for(milliseconds(20));
    (void)a.send(make_frame(0x80, {}));
  });
  can_frame f{};
  EXPECT_TRUE(b.receive(f, microseconds(2'000'000)));
  t.join();
  EXPECT_FALSE(b.receive(f, microseconds(1000)));
}

TEST(UserBus, FullQueueCountsOverflowsAndBusOffRefusesToSend) {
  auto hub = std::make_shared<UserBusHub>();
  UserBus a(hub, "can0"), b(hub, "can0");
  for (int i = 0; i < 5000; ++i) (void)a.send(make_frame(0x80, {}));
  EXPECT_EQ(b.counters().overflows, 5000u - 4096u);
  can_frame f{};
  while (b.receive(f, microseconds(0))) {
  }
  can_frame off{};
  off.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  off.can_dlc = CAN_ERR_DLC;
  hub->inject_error(off);
  ASSERT_TRUE(b.receive(f, microseconds(0)));
  EXPECT_TRUE(f.can_id & CAN_ERR_FLAG);
  EXPECT_EQ(b.state(), BusState::kBusOff);
  EXPECT_FALSE(b.send(make_frame(0x80, {})));
  can_frame restarted{};
  restarted.can_id = CAN_ERR_FLAG | CAN_ERR_RESTARTED;
  hub->inject_error(restarted);
  ASSERT_TRUE(b.receive(f, microseconds(0)));
  EXPECT_EQ(b.state(), BusState::kActive);
  can_frame passive{};
  passive.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  passive.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  hub->inject_error(passive);
  ASSERT_TRUE(b.receive(f, microseconds(0)));
  EXPECT_EQ(b.state(), BusState::kPassive);
  EXPECT_EQ(b.counters().error_frames, 3u);
}

std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

bool receive_id(CanBus& b, canid_t id, int ms = 2000) {
  can_frame f{};
  const auto end = Clock::now() + milliseconds(ms);
  while (Clock::now() < end)
    if (b.receive(f, microseconds(10000)) && f.can_id == id) return true;
  return false;
}

TEST(UdpBus, CarriesFramesBetweenEndpointsAndSurvivesItsRelayLeaving) {
  const std::string spec = "udp:" + std::to_string(free_port());
  auto relay = open_bus(spec);
  auto b = open_bus(spec);
  auto c = open_bus(spec);
  std::this_thread::sleep_for(milliseconds(300));  // hellos
  ASSERT_TRUE(b->send(make_frame(0x201, {0xAA})));
  EXPECT_TRUE(receive_id(*relay, 0x201));
  EXPECT_TRUE(receive_id(*c, 0x201));
  ASSERT_TRUE(relay->send(make_frame(0x080, {})));
  EXPECT_TRUE(receive_id(*b, 0x080));
  EXPECT_TRUE(receive_id(*c, 0x080));
  // bad input on the port: counted and dropped, the bus goes on
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(static_cast<std::uint16_t>(std::stoi(spec.substr(4))));
  const char junk[] = "not a CAN frame";
  (void)::sendto(fd, junk, sizeof junk, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  ::close(fd);
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(relay->counters().bad_input, 1u);
  // the relay leaves: one of the others takes over within about a second
  relay.reset();
  std::this_thread::sleep_for(milliseconds(1800));
  ASSERT_TRUE(b->send(make_frame(0x202, {})));
  EXPECT_TRUE(receive_id(*c, 0x202, 3000));
}

TEST(OpenBus, BadSpecsAreNamed) {
  EXPECT_THROW((void)open_bus("can0"), CanBusError);
  EXPECT_THROW((void)open_bus("udp:80"), CanBusError);
  EXPECT_THROW((void)open_bus("serial:/dev/ttyUSB0"), CanBusError);
  try {
    (void)open_bus("udp:notaport");
    FAIL();
  } catch (const CanBusError& e) {
    EXPECT_NE(std::string(e.what()).find("udp:notaport"), std::string::npos);
  }
}

TEST(Candump, FormatIsCandumpLog) {
  const can_frame sdo = make_frame(0x601, {0x40, 0x41, 0x60, 0, 0, 0, 0, 0});
  EXPECT_EQ(format_candump(sdo, 1700000000.0, "can0"),
            "(1700000000.000000) can0 601#4041600000000000");
  EXPECT_EQ(format_candump(canopen::sync(), 1.25, "vcan0"), "(1.250000) vcan0 080#");
  can_frame ext = make_frame(0x12345 | CAN_EFF_FLAG, {0xDE, 0xAD});
  EXPECT_EQ(format_candump(ext, 2.0, "can1"), "(2.000000) can1 00012345#DEAD");
  can_frame rtr = make_frame(0x705 | CAN_RTR_FLAG, {});
  EXPECT_EQ(format_candump(rtr, 2.0, "can1"), "(2.000000) can1 705#R");
}

TEST(Candump, ParsesWhatItWritesAndRejectsTheRest) {
  const can_frame f = make_frame(0x1A5, {1, 2, 3, 4, 5, 6, 7, 8});
  const auto line = parse_candump(format_candump(f, 1700000000.123456, "can0"));
  ASSERT_TRUE(line);
  EXPECT_EQ(line->iface, "can0");
  EXPECT_NEAR(line->time_s, 1700000000.123456, 1e-6);
  EXPECT_EQ(line->frame.can_id, 0x1A5u);
  EXPECT_EQ(line->frame.can_dlc, 8);
  EXPECT_EQ(line->frame.data[7], 8);
  for (const char* bad :
       {"", "1.0 can0 123#00", "(1.0) can0 1234#00", "(1.0) can0 123#0", "(x) can0 123#00",
        "(1.0) can0 800#00", "(1.0) can0 123#112233445566778899", "(-1.0) can0 123#00",
        "(inf) can0 123#00", "( 1.0) can0 123#00", "(0x1p3) can0 123#00",
        "(1.0) averyveryverylongname 123#00", "(1.0) can/0 123#00",
        "(1797142006802933999996) can0 601#4000000036", "(10) can0 60000081#0040"})
    EXPECT_FALSE(parse_candump(bad)) << bad;
  // found by fuzz_candump: an interface name with NUL bytes, which could not be written back
  EXPECT_FALSE(parse_candump(std::string_view("(1.000615) ca\0n0 20000080#00", 28)));
  EXPECT_TRUE(parse_candump("(1.000615) vcan0 20000080#00"));
}

TEST(Candump, LoggerWritesEveryFrameOffTheCallingThread) {
  const std::string path = ::testing::TempDir() + "/exo_candump_test.log";
  {
    CandumpLogger log(path);
    auto hub = std::make_shared<UserBusHub>();
    // the bus goes before the logger has written everything: the lines keep its name
    LoggedBus a(std::make_unique<UserBus>(hub, "a_long_bus_name"), log);
    UserBus b(hub, "can0");
    for (int i = 0; i < 1000; ++i)
      (void)a.send(make_frame(0x200 + static_cast<canid_t>(i % 100), {1}));
  }
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const auto parsed = parse_candump(line);
    ASSERT_TRUE(parsed) << line;
    EXPECT_EQ(parsed->iface, "a_long_bus_name");
    ++n;
  }
  EXPECT_EQ(n, 1000);
}

TEST(Canopen, StatuswordDecodingAndControlwordCommands) {
  namespace co = canopen;
  EXPECT_EQ(co::decode_statusword(0x0250), co::DriveState::kSwitchOnDisabled);
  EXPECT_EQ(co::decode_statusword(0x0231), co::DriveState::kReadyToSwitchOn);
  EXPECT_EQ(co::decode_statusword(0x0233), co::DriveState::kSwitchedOn);
  EXPECT_EQ(co::decode_statusword(0x0237), co::DriveState::kOperationEnabled);
  EXPECT_EQ(co::decode_statusword(0x0217), co::DriveState::kQuickStopActive);
  EXPECT_EQ(co::decode_statusword(0x021F), co::DriveState::kFaultReactionActive);
  EXPECT_EQ(co::decode_statusword(0x0218), co::DriveState::kFault);
  for (auto s : {co::DriveState::kSwitchOnDisabled, co::DriveState::kReadyToSwitchOn,
                 co::DriveState::kSwitchedOn, co::DriveState::kOperationEnabled,
                 co::DriveState::kQuickStopActive, co::DriveState::kFault})
    EXPECT_EQ(co::decode_statusword(co::encode_state(s)), s);
  EXPECT_EQ(co::decode_controlword(0x06), co::DriveCommand::kShutdown);
  EXPECT_EQ(co::decode_controlword(0x07), co::DriveCommand::kSwitchOn);
  EXPECT_EQ(co::decode_controlword(0x0F), co::DriveCommand::kEnableOperation);
  EXPECT_EQ(co::decode_controlword(0x02), co::DriveCommand::kQuickStop);
  EXPECT_EQ(co::decode_controlword(0x00), co::DriveCommand::kDisableVoltage);
  EXPECT_EQ(co::frame_bits_worst(8), 135);
  EXPECT_EQ(co::frame_bits_worst(0), 55);
  EXPECT_EQ(co::frame_bits_nominal(8), 111);
}

}  // namespace
}  // namespace exo::hil
