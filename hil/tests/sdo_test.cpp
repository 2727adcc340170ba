// hil/tests/sdo_test.cpp: the SDO client against the server, frame by frame: expedited and
// segmented transfers both ways, abort codes, the toggle bit, timeouts.
#include <gtest/gtest.h>

#include <string>

#include "exo/hil/canopen.hpp"
#include "exo/hil/sdo.hpp"

namespace exo::hil {
namespace {

namespace co = canopen;

struct Link {
  Link() : hub(std::make_shared<UserBusHub>()), client_bus(hub, "c"), server_bus(hub, "s") {
    od.add({0x6060, 0, "mode", 1, true, true, 0, {}, {}, {}});
    od.add({0x1017, 0, "heartbeat", 2, true, true, 0, {}, {}, {}});
    od.add({0x1000, 0, "device type", 4, true, false, 0x00020192, {}, {}, {}});
    od.add(
        {0x1008, 0, "name", 0, true, false, 0, "a name longer than four bytes: 37 chars", {}, {}});
    od.add({0x2001, 0, "joint", 0, true, true, 0, "", {}, {}});
  }
  /// Passes frames both ways until the client is done (or nothing moves).
  void pump() {
    can_frame f{};
    for (int i = 0; i < 100; ++i) {
      bool moved = false;
      while (server_bus.receive(f, std::chrono::microseconds(0))) {
        moved = true;
        ++requests;
        if (!drop_next_answer && (!corrupt || !corrupt(f))) {
          if (auto r = server.handle(f)) (void)server_bus.send(*r);
        }
        drop_next_answer = false;
      }
      while (client_bus.receive(f, std::chrono::microseconds(0))) {
        moved = true;
        (void)client.on_frame(client_bus, f, now);
      }
      if (!moved) return;
    }
  }
  std::shared_ptr<UserBusHub> hub;
  UserBus client_bus, server_bus;
  ObjectDictionary od;
  SdoServer server{od, 5};
  SdoClient client{5};
  Clock::time_point now{};
  int requests = 0;
  bool drop_next_answer = false;
  std::function<bool(can_frame&)> corrupt;
};

TEST(Sdo, ExpeditedDownloadUsesTheSizedCommandBytes) {
  Link l;
  can_frame seen{};
  l.corrupt = [&](can_frame& f) {
    seen = f;
    return false;
  };
  ASSERT_TRUE(l.client.download_value(l.client_bus, 0x6060, 0, 10, 1, l.now,
                                      std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.state(), SdoClient::State::kDone);
  EXPECT_EQ(seen.can_id, 0x605u);
  EXPECT_EQ(seen.data[0], 0x2F);  // 1 byte
  EXPECT_EQ(seen.data[1], 0x60);
  EXPECT_EQ(seen.data[2], 0x60);
  EXPECT_EQ(l.od.get(0x6060, 0), 10u);
  l.client.clear();
  ASSERT_TRUE(l.client.download_value(l.client_bus, 0x1017, 0, 50, 2, l.now,
                                      std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(seen.data[0], 0x2B);  // 2 bytes
  EXPECT_EQ(l.od.get(0x1017, 0), 50u);
}

TEST(Sdo, ExpeditedUpload) {
  Link l;
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x1000, 0, l.now, std::chrono::milliseconds(100)));
  l.pump();
  ASSERT_EQ(l.client.state(), SdoClient::State::kDone);
  EXPECT_EQ(l.client.value(), 0x00020192u);
  EXPECT_EQ(l.client.data().size(), 4u);
}

TEST(Sdo, SegmentedUploadAndDownload) {
  Link l;
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x1008, 0, l.now, std::chrono::milliseconds(100)));
  l.pump();
  ASSERT_EQ(l.client.state(), SdoClient::State::kDone);
  const auto d = l.client.data();
  EXPECT_EQ(std::string(d.begin(), d.end()), "a name longer than four bytes: 37 chars");
  EXPECT_EQ(l.requests, 1 + 6);  // initiate + ceil(39 / 7) segments
  l.client.clear();
  const std::string name = "right_knee_flex_ext";  // 19 bytes: 3 segments
  ASSERT_TRUE(l.client.download(l.client_bus, 0x2001, 0,
                                {reinterpret_cast<const std::uint8_t*>(name.data()), name.size()},
                                l.now, std::chrono::milliseconds(100)));
  l.pump();
  ASSERT_EQ(l.client.state(), SdoClient::State::kDone);
  EXPECT_EQ(l.od.find(0x2001, 0)->text, name);
}

TEST(Sdo, EmptyStringAndUnsizedExpeditedDownload) {
  Link l;
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x2001, 0, l.now, std::chrono::milliseconds(100)));
  l.pump();
  ASSERT_EQ(l.client.state(), SdoClient::State::kDone);  // an empty string: segmented, size 0
  EXPECT_EQ(l.client.data().size(), 0u);
  // an expedited download that does not indicate its size writes the object's size
  can_frame q = make_frame(0x605, {0x22, 0x17, 0x10, 0, 100, 0, 0xFF, 0xFF});
  const auto r = l.server.handle(q);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->data[0], 0x60);
  EXPECT_EQ(l.od.get(0x1017, 0), 100u);
}

TEST(Sdo, AbortCodesReachTheClient) {
  Link l;
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x6099, 0, l.now, std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.state(), SdoClient::State::kFailed);
  EXPECT_EQ(l.client.abort_code(), co::kAbortNoObject);
  EXPECT_EQ(co::describe_abort(l.client.abort_code()),
            "0x06020000 (object does not exist in the object dictionary)");
  l.client.clear();
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x1000, 3, l.now, std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.abort_code(), co::kAbortNoSubindex);
  l.client.clear();
  ASSERT_TRUE(l.client.download_value(l.client_bus, 0x1000, 0, 1, 4, l.now,
                                      std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.abort_code(), co::kAbortReadOnly);
  l.client.clear();
  ASSERT_TRUE(l.client.download_value(l.client_bus, 0x1017, 0, 1, 4, l.now,
                                      std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.abort_code(), co::kAbortLength);  // a 2-byte object written with 4
}

TEST(Sdo, ToggleErrorAbortsTheSegmentedTransfer) {
  Link l;
  int segment = 0;
  l.corrupt = [&](can_frame& f) {
    if ((f.data[0] >> 5) == 3 && ++segment == 2) f.data[0] ^= 0x10;  // the 2nd request's toggle
    return false;
  };
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x1008, 0, l.now, std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.state(), SdoClient::State::kFailed);
  EXPECT_EQ(l.client.abort_code(), co::kAbortToggle);
}

TEST(Sdo, TimeoutAbortsAndTellsTheServer) {
  Link l;
  l.drop_next_answer = true;
  ASSERT_TRUE(l.client.upload(l.client_bus, 0x1000, 0, l.now, std::chrono::milliseconds(100)));
  l.pump();
  EXPECT_EQ(l.client.state(), SdoClient::State::kBusy);
  l.client.poll(l.client_bus, l.now + std::chrono::milliseconds(99));
  EXPECT_EQ(l.client.state(), SdoClient::State::kBusy);
  l.client.poll(l.client_bus, l.now + std::chrono::milliseconds(100));
  EXPECT_EQ(l.client.state(), SdoClient::State::kFailed);
  EXPECT_TRUE(l.client.timed_out());
  EXPECT_EQ(l.client.abort_code(), co::kAbortTimeout);
  can_frame f{};
  ASSERT_TRUE(l.server_bus.receive(f, std::chrono::microseconds(0)));
  EXPECT_EQ(f.data[0], 0x80);
  EXPECT_EQ(co::get_u32(f.data + 4), co::kAbortTimeout);
  // a second transfer cannot start while one runs; it can after
  l.client.clear();
  EXPECT_TRUE(l.client.upload(l.client_bus, 0x1000, 0, l.now, std::chrono::milliseconds(100)));
  EXPECT_FALSE(l.client.upload(l.client_bus, 0x1000, 0, l.now, std::chrono::milliseconds(100)));
}

TEST(Sdo, MalformedRequestsAreAbortedNotTrusted) {
  ObjectDictionary od;
  od.add({0x6060, 0, "mode", 1, true, true, 0, {}, {}, {}});
  SdoServer s(od, 5);
  can_frame shortf = make_frame(0x605, {0x2F, 0x60, 0x60});
  auto r = s.handle(shortf);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->data[0], 0x80);
  can_frame unknown = make_frame(0x605, {0xE0, 0x60, 0x60, 0, 0, 0, 0, 0});  // ccs 7
  r = s.handle(unknown);
  ASSERT_TRUE(r);
  EXPECT_EQ(co::get_u32(r->data + 4), co::kAbortCommand);
  can_frame other = make_frame(0x606, {0x40, 0x60, 0x60, 0, 0, 0, 0, 0});  // another node's
  EXPECT_FALSE(s.handle(other));
}

}  // namespace
}  // namespace exo::hil
