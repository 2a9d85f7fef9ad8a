// lieact_controller --dds (docs/transport.md): the Linux controller subscribes to DDS itself.
// Features and commands are pushed into the control task's inbox as they arrive, in Cyclone's
// receive thread (transport::run_bridge with a DirectInbox: a data_available listener, no poll,
// no extra thread hop), after the same decoding and validation as a wire frame from any other
// link: each item is encoded as its wire frame and decoded by the wire decoder in the
// controller's scalar, with a sequence number. The bridge serializes every push (one mutex), so
// the DDS input is the inbox's single producer; the socket pair to the node's wire link carries
// only the clock-offset exchange and the status (published on DDS by the bridge loop's thread).
#include <lieact/host/transport/bridge.hpp>

#include "controller_node.hpp"

#include <lieact/control/timing.hpp>
#include <lieact/hal/clock.hpp>

#include <atomic>
#include <cstdio>
#include <thread>

namespace lieact::app {

namespace {

/// The task's inbox behind transport::DirectInbox; host CLOCK_MONOTONIC -> controller time by
/// the controller's own clock (same host, read back to back: no exchange needed).
class TaskInbox final : public transport::DirectInbox {
 public:
  TaskInbox(Task& task, const hal::Clock& clock) noexcept : task_(task), clock_(clock) {}

  Result feature(const wire::FeatureMessage<double>& m, std::int64_t sent_ns) override {
    wire::FeatureMessage<double> c = m;
    const TimeNs off = offset();
    c.feature.t = TimeSpan{m.feature.t.begin + off, m.feature.t.end + off};
    std::uint8_t buf[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_feature(c, seq_, buf, sizeof buf);
    if (!e.ok()) return Result::Invalid;
    const auto d = wire::decode_feature<Scalar>(buf, e.size);
    if (!d.ok()) return Result::Invalid;
    ++seq_;
    if (!task_.push_feature(d.value, d.sequence)) return Result::Full;
    // Publisher -> inbox latency (the benchmark's measure): both stamps CLOCK_MONOTONIC.
    latency_.add(transport::monotonic_ns() - sent_ns);
    return Result::Pushed;
  }

  Result command(const wire::Command<double>& cmd) override {
    wire::Command<double> c = cmd;
    c.stamp = cmd.stamp + offset();
    std::uint8_t buf[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_command(c, seq_, buf, sizeof buf);
    if (!e.ok()) return Result::Invalid;
    const auto d = wire::decode_command<Scalar>(buf, e.size);
    if (!d.ok()) return Result::Invalid;
    ++seq_;
    return task_.push_command(d.value, d.sequence) ? Result::Pushed : Result::Full;
  }

  const control::TimingStats<6>& latency() const noexcept { return latency_; }

 private:
  TimeNs offset() const noexcept { return clock_.now() - transport::monotonic_ns(); }

  Task& task_;
  const hal::Clock& clock_;
  std::uint32_t seq_ = 1;
  control::TimingStats<6> latency_;
};

std::atomic<bool> g_dds_stop{false};
std::thread g_dds_thread;

}  // namespace

void start_dds_input(int fd, Task& task, const hal::Clock& clock, unsigned domain, const char* sec_dir,
                     const char* sec_who) {
  static TaskInbox inbox(task, clock);
  transport::BridgeOptions o;
  o.domain = static_cast<dds_domainid_t>(domain);
  if (sec_dir != nullptr && sec_who != nullptr) o.security = transport::security_from_dir(sec_dir, sec_who);
  o.stop = &g_dds_stop;
  o.inbox = &inbox;
  g_dds_thread = std::thread([fd, o, in = &inbox]() {
    try {
      host::stream::Link link(fd, false, "dds input");
      const transport::BridgeCounts c = transport::run_bridge(link, o);
      const auto& l = in->latency();
      std::fprintf(stderr, "controller: dds input: clock samples %d, features %llu, commands %llu, invalid %llu, inbox full %llu, "
                   "publishers lost %llu, status %llu\n",
                   c.clock_samples, static_cast<unsigned long long>(c.forwarded),
                   static_cast<unsigned long long>(c.commands), static_cast<unsigned long long>(c.invalid),
                   static_cast<unsigned long long>(c.inbox_full),
                   static_cast<unsigned long long>(c.publishers_lost), static_cast<unsigned long long>(c.statuses));
      std::fprintf(stderr, "controller: dds input: publisher -> inbox latency us n %llu p50 %.1f p99 %.1f max %.1f\n",
                   static_cast<unsigned long long>(l.count()), 1e-3 * static_cast<double>(l.p50()),
                   1e-3 * static_cast<double>(l.p99()), 1e-3 * static_cast<double>(l.max()));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "controller: dds input: %s\n", e.what());
    }
  });
}

void stop_dds_input() {
  g_dds_stop.store(true);
  if (g_dds_thread.joinable()) g_dds_thread.join();
}

}  // namespace lieact::app
