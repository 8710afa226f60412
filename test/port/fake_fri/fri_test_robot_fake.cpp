// The adapter test's robot side for the fake SDKs: an in-memory IConnection
// carrying the fake's wire format into the fake ClientApplication.
#include <cstddef>

#include <friClientApplication.h>
#include <friFakeWire.h>

#include "fri_test_robot.hpp"
#include "hitflux/port/fri_udp_connection.hpp"

namespace hitflux::test {

namespace fake = KUKA::FRI::fake;

namespace {
class MemoryConnection final : public KUKA::FRI::IConnection {
 public:
  bool open(int, const char*) override { return open_ = true; }
  void close() override { open_ = false; }
  bool isOpen() const override { return open_; }
  int receive(char* buffer, hitflux::port::FriMessageSize max_size) override {
    if (inbox_size_ <= 0 || inbox_size_ > static_cast<int>(max_size)) return -1;
    for (int i = 0; i < inbox_size_; ++i) buffer[i] = inbox_[i];
    const int n = inbox_size_;
    inbox_size_ = 0;
    return n;
  }
  bool send(const char* buffer, hitflux::port::FriMessageSize size) override {
    if (static_cast<int>(size) > fake::kMaxMessage || static_cast<int>(size) <= 0) return false;
    for (int i = 0; i < static_cast<int>(size); ++i) outbox_[i] = buffer[i];
    outbox_size_ = static_cast<int>(size);
    ++sent_;
    return true;
  }
  char inbox_[fake::kMaxMessage] = {};
  int inbox_size_ = 0;
  char outbox_[fake::kMaxMessage] = {};
  int outbox_size_ = 0;
  int sent_ = 0;

 private:
  bool open_ = false;
};

fake::MonitoringMessage to_wire(const FriRobotMessage& m) {
  fake::MonitoringMessage w;
  w.session_state = m.session_state;
  w.quality = m.quality;
  w.command_mode = m.command_mode;
  w.send_period_ms = m.send_period_ms;
  w.sequence = m.sequence;
  w.timestamp_sec = m.timestamp_sec;
  w.timestamp_nanosec = m.timestamp_nanosec;
  w.fields = fake::kHasTimestamp | (m.has_measured_position ? fake::kHasMeasuredPosition : 0u) |
             (m.has_measured_torque ? fake::kHasMeasuredTorque : 0u) |
             (m.has_external_torque ? fake::kHasExternalTorque : 0u) |
             (m.has_ipo_position ? fake::kHasIpoPosition : 0u);
  for (int j = 0; j < 7; ++j) {
    w.measured_position[j] = m.measured_position[j];
    w.measured_torque[j] = m.measured_torque[j];
    w.external_torque[j] = m.external_torque[j];
    w.ipo_position[j] = m.ipo_position[j];
  }
  return w;
}
}  // namespace

struct FriTestRobot::Impl {
  explicit Impl(KUKA::FRI::LBRClient& client) : app(connection, client) {
    static_cast<void>(app.connect(30200, nullptr));
  }
  MemoryConnection connection;
  KUKA::FRI::ClientApplication app;
};

FriTestRobot::FriTestRobot(KUKA::FRI::LBRClient& client) : impl_(std::make_unique<Impl>(client)) {}
FriTestRobot::~FriTestRobot() = default;

bool FriTestRobot::exchange(const FriRobotMessage& message, FriClientReply& reply) {
  MemoryConnection& c = impl_->connection;
  c.inbox_size_ = fake::encode(to_wire(message), c.inbox_, fake::kMaxMessage);
  const int sent_before = c.sent_;
  const bool stepped = impl_->app.step();
  fake::CommandMessage command;
  if (c.sent_ != sent_before && fake::decode(c.outbox_, c.outbox_size_, command)) {
    reply = FriClientReply{};
    reply.has_joint_position = command.has_joint_position != 0;
    reply.has_torque = command.has_torque != 0;
    for (int j = 0; j < 7; ++j) {
      reply.joint_position[j] = command.joint_position[j];
      reply.torque[j] = command.torque[j];
    }
  }
  return stepped;
}

bool FriTestRobot::exchange_corrupt(const FriRobotMessage& message) {
  MemoryConnection& c = impl_->connection;
  c.inbox_size_ = fake::encode(to_wire(message), c.inbox_, fake::kMaxMessage);
#if FRI_CLIENT_VERSION_MAJOR >= 2
  c.inbox_[c.inbox_size_ - 1] = static_cast<char>(c.inbox_[c.inbox_size_ - 1] ^ 0x5a);  // CRC
#else
  c.inbox_size_ -= 3;  // truncated
#endif
  return impl_->app.step();
}

int FriTestRobot::replies() const { return impl_->connection.sent_; }

}  // namespace hitflux::test
