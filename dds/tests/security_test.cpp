// DDS-Security (issue 22): only the controller's identity commands the motors. A secure "sim"
// participant reads exo/command while talkers try to write it: the genuine controller (the
// control: its samples arrive), a participant without security, one whose certificate and
// documents come from another keystore's CAs, the genuine monitor identity with permissions it
// forged (signed by a look-alike permissions CA) and with that CA trusted locally, and the
// read-only monitor writing exo/command. The attackers are made with Fast DDS's own API, past
// exohil's keystore check, as an attacker's program would be. Keystores: scripts/keystore.sh.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "exo/dds/participant.hpp"
#include "exo/dds/security.hpp"
#include "exo_msgsPubSubTypes.h"

namespace exo::dds {
namespace {

namespace fs = std::filesystem;
namespace fdds = eprosima::fastdds::dds;
using CommandWriter = Writer<msg::MotorCommand, msg::MotorCommandPubSubType>;
using CommandReader = Reader<msg::MotorCommand, msg::MotorCommandPubSubType>;

int test_domain() { return 100 + static_cast<int>(getpid() % 100); }

void run(const std::string& command) { ASSERT_EQ(std::system(command.c_str()), 0) << command; }

class DdsSecure : public ::testing::Test {
 protected:
  static fs::path dir() {
    return fs::temp_directory_path() / ("exo_secure_" + std::to_string(getpid()));
  }
  static std::string keystore(const char* name) { return (dir() / name).string(); }

  static void SetUpTestSuite() {
    fs::remove_all(dir());
    fs::create_directories(dir());
    const std::string ks = std::string(EXO_KEYSTORE_SH) + " -k ";
    run(ks + keystore("good") + " init > /dev/null");
    run(ks + keystore("rogue") + " init > /dev/null");
    // forged: the genuine monitor's certificate and key, with permissions to publish exo/command
    // signed by the rogue keystore's permissions CA (a look-alike: same names)
    run("cp -r " + keystore("good") + " " + keystore("forged"));
    const fs::path m = dir() / "forged/enclaves/monitor";
    run("sed 's|<publish><topics>|<publish><topics><topic>exo/command</topic>|' " +
        (m / "permissions.xml").string() + " > " + (m / "forged.xml").string());
    run("openssl smime -sign -text -md sha256 -in " + (m / "forged.xml").string() + " -out " +
        (m / "permissions.p7s").string() + " -signer " + keystore("rogue") +
        "/ca/permissions_ca.cert.pem -inkey " + keystore("rogue") +
        "/private/permissions_ca.key.pem");
    // forged_ca: the same, with the look-alike permissions CA (and its governance) trusted
    run("cp -r " + keystore("forged") + " " + keystore("forged_ca"));
    run("cp " + keystore("rogue") + "/ca/permissions_ca.cert.pem " + keystore("forged_ca") +
        "/ca/permissions_ca.cert.pem");
    run("cp " + keystore("rogue") + "/governance.p7s " + keystore("forged_ca") + "/governance.p7s");
    // one_ca: one CA for identity and permissions, which Fast DDS 2.9.1 must never be given
    run("cp -r " + keystore("good") + " " + keystore("one_ca"));
    run("cp " + keystore("one_ca") + "/ca/identity_ca.cert.pem " + keystore("one_ca") +
        "/ca/permissions_ca.cert.pem");
  }
  static void TearDownTestSuite() { fs::remove_all(dir()); }

  /// A talker the way an attacker's program would make one: Fast DDS's API, the security
  /// properties of the keystore's enclave, no preflight. Writes exo/command at 100 Hz for
  /// `seconds`; returns how many samples the secure simulator's reader took meanwhile.
  static int raw_talker_delivers(const Security& s, CommandReader& sim_reader, double seconds,
                                 bool* created) {
    fdds::DomainParticipantQos qos;
    for (const auto& [k, v] : security_properties(s))
      qos.properties().properties().emplace_back(k, v);
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipant* p = factory->create_participant(test_domain(), qos);
    *created = p != nullptr;
    if (p == nullptr) return count_for(sim_reader, seconds, nullptr);
    fdds::TypeSupport type(new msg::MotorCommandPubSubType());
    (void)type.register_type(p);
    fdds::Topic* topic =
        p->create_topic(kCommandTopic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* pub = p->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriter* w = topic != nullptr && pub != nullptr
                              ? pub->create_datawriter(topic, fdds::DATAWRITER_QOS_DEFAULT)
                              : nullptr;
    const int got = count_for(sim_reader, seconds, w);
    (void)p->delete_contained_entities();
    (void)factory->delete_participant(p);
    return got;
  }

  /// Takes what the reader gets for `seconds`, writing a command every 10 ms with w (if any).
  static int count_for(CommandReader& reader, double seconds, fdds::DataWriter* w) {
    int got = 0;
    msg::MotorCommand c, in;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (std::uint64_t k = 1; std::chrono::steady_clock::now() < end; ++k) {
      c.header().tick(k);
      if (w != nullptr) (void)w->write(&c);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      while (reader.take(in)) ++got;
    }
    return got;
  }
};

TEST_F(DdsSecure, OnlyTheControllersIdentityCommandsTheMotors) {
  Participant sim(test_domain(), default_qos_path(), Transport::kUdp,
                  Security{keystore("good"), "sim"});
  CommandReader reader(sim, kCommandTopic, Timing::kRealtime);

  // the control: the genuine controller's commands arrive (after the ~0.1-1 s handshake)
  {
    Participant ctl(test_domain(), default_qos_path(), Transport::kUdp,
                    Security{keystore("good"), "controller"});
    CommandWriter writer(ctl, kCommandTopic, Timing::kRealtime);
    ASSERT_TRUE(wait_matched(std::chrono::seconds(10), writer, reader));
    msg::MotorCommand c, in;
    int got = 0;
    for (int k = 0; k < 100 && got == 0; ++k) {
      c.header().tick(static_cast<std::uint64_t>(k));
      ASSERT_TRUE(writer.write(c));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      while (reader.take(in)) ++got;
    }
    EXPECT_GT(got, 0) << "the genuine controller";
  }
  // N1: no security at all
  {
    Participant plain(test_domain(), default_qos_path(), Transport::kUdp, std::nullopt);
    CommandWriter writer(plain, kCommandTopic, Timing::kRealtime);
    int got = 0;
    msg::MotorCommand c, in;
    for (int k = 0; k < 250; ++k) {
      c.header().tick(static_cast<std::uint64_t>(k));
      (void)writer.write(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      while (reader.take(in)) ++got;
    }
    EXPECT_EQ(got, 0) << "a participant without security";
    EXPECT_EQ(writer.matched(), 0);
  }
  bool created = false;
  // N2: a controller certified, governed and permitted by another keystore's CAs
  EXPECT_EQ(raw_talker_delivers({keystore("rogue"), "controller"}, reader, 2.5, &created), 0)
      << "a certificate of another CA";
  // N5: the genuine monitor's identity with permissions it signed with a look-alike CA
  EXPECT_EQ(raw_talker_delivers({keystore("forged"), "monitor"}, reader, 2.5, &created), 0)
      << "forged permissions";
  // N6: the same, with the look-alike permissions CA trusted locally
  EXPECT_EQ(raw_talker_delivers({keystore("forged_ca"), "monitor"}, reader, 2.5, &created), 0)
      << "forged permissions and a forged permissions CA";
  // N3: the genuine, read-only monitor writing exo/command: refused locally
  {
    Participant monitor(test_domain(), default_qos_path(), Transport::kUdp,
                        Security{keystore("good"), "monitor"});
    EXPECT_THROW(CommandWriter(monitor, kCommandTopic, Timing::kRealtime), DdsError);
    msg::MotorCommand in;
    EXPECT_FALSE(reader.take(in));
  }
}

TEST_F(DdsSecure, ABadKeystoreIsNamedBeforeFastDdsSeesIt) {
  const auto refused = [](const Security& s, const std::string& what) {
    try {
      check_keystore(s);
      ADD_FAILURE() << "accepted: " << s.keystore << " " << s.enclave;
    } catch (const DdsError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(check_keystore({keystore("good"), "sim"}));
  refused({keystore("one_ca"), "sim"}, "permissions_ca.cert.pem: the same key as the identity CA");
  refused({keystore("forged"), "monitor"},
          "enclaves/monitor/permissions.p7s: not signed by ca/permissions_ca.cert.pem");
  refused({keystore("good"), "nobody"}, "no identity 'nobody'");
  refused({keystore("missing"), "sim"}, "missing: not a folder");
  // a key that is not the certificate's; a certificate of another CA; a file gone
  run("cp -r " + keystore("good") + " " + keystore("mixed"));
  run("cp " + keystore("good") + "/enclaves/push/key.pem " + keystore("mixed") +
      "/enclaves/sim/key.pem");
  run("cp " + keystore("rogue") + "/enclaves/controller/cert.pem " + keystore("mixed") +
      "/enclaves/controller/cert.pem");
  run("rm " + keystore("mixed") + "/enclaves/record/permissions.p7s");
  refused({keystore("mixed"), "sim"}, "enclaves/sim/key.pem: not the key of cert.pem");
  refused({keystore("mixed"), "controller"},
          "enclaves/controller/cert.pem: not issued by ca/identity_ca.cert.pem");
  refused({keystore("mixed"), "record"}, "enclaves/record/permissions.p7s: missing");
  // and a participant is not made from a bad keystore
  EXPECT_THROW(Participant(test_domain(), default_qos_path(), Transport::kUdp,
                           Security{keystore("one_ca"), "sim"}),
               DdsError);
}

}  // namespace
}  // namespace exo::dds
