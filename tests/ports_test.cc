// dds/ports.h: who holds a UDP port, and the participant ids the launcher takes (no DDS).
#include "dronegame/dds/ports.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

#include "dronegame/dds/node.h"

namespace dronegame::dds {
namespace {

/// A UDP socket bound to 127.0.0.1:port (0: any free port); closed with the object.
class BoundSocket {
 public:
  explicit BoundSocket(int port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    socklen_t len = sizeof a;
    if (ok_ && ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0) port_ = ntohs(a.sin_port);
  }
  ~BoundSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return ok_; }
  int port() const { return port_; }

 private:
  int fd_;
  bool ok_ = false;
  int port_ = 0;
};

TEST(Ports, HolderOfABoundPortIsThisProcess) {
  BoundSocket s(0);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(UdpPortHeldBySelf(s.port()));
  EXPECT_EQ(UdpPortHolder(s.port()), "pid " + std::to_string(::getpid()) + " (ports_test)");
}

TEST(Ports, AFreePortHasNoHolder) {
  int port = 0;
  {
    BoundSocket s(0);
    ASSERT_TRUE(s.ok());
    port = s.port();
  }
  EXPECT_EQ(UdpPortHolder(port), "");
  EXPECT_FALSE(UdpPortHeldBySelf(port));
}

TEST(Ports, MappingIsTheRtpsOne) {
  const PortMapping m;
  EXPECT_EQ(m.metatraffic_port(0, 0), 7410);
  EXPECT_EQ(m.user_port(0, 0), 7411);
  EXPECT_EQ(m.metatraffic_port(58, 3), 7400 + 250 * 58 + 10 + 6);
}

TEST(Ports, FreeIdsSkipOnesWhosePortsAreHeld) {
  // A mapping moved below the DDS range (ports 20290..), so no real participant is in the way.
  PortMapping m;
  m.base = 20000;
  m.domain_gain = 40;
  const int domain = 7;
  BoundSocket meta0(m.metatraffic_port(domain, 0));  // id 0: its discovery port
  BoundSocket user2(m.user_port(domain, 2));          // id 2: its user-traffic port
  ASSERT_TRUE(meta0.ok() && user2.ok()) << "ports of the test range are in use on this host";
  const std::vector<int> ids = FreeParticipantIds(m, domain, 3, 10);
  EXPECT_EQ(ids, (std::vector<int>{1, 3, 4}));
  try {
    FreeParticipantIds(m, domain, 9, 10);
    FAIL() << "no error for too few free ids";
  } catch (const DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("8 free participant ids of the 9"), std::string::npos) << what;
    EXPECT_NE(what.find("UDP port " + std::to_string(m.metatraffic_port(domain, 0)) + " held by pid " +
                        std::to_string(::getpid())),
              std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace dronegame::dds
