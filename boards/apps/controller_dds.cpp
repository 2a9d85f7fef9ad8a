// lieact_controller --dds (docs/transport.md): the Linux controller subscribes to DDS itself. A
// thread of this process runs the bridge loop (transport::run_bridge: activation and command
// topics in, status topics out, clock-offset exchange) over one end of a socket pair; the node's
// wire link reads the other end, so DDS input takes the same decoding and validation path as
// every other link (sequence numbers, freshness, the inbox's single producer).
#include <lieact/host/transport/bridge.hpp>

#include <atomic>
#include <cstdio>
#include <thread>

namespace lieact::app {

namespace {
std::atomic<bool> g_dds_stop{false};
std::thread g_dds_thread;
}  // namespace

void start_dds_input(int fd, unsigned domain, const char* sec_dir, const char* sec_who) {
  transport::BridgeOptions o;
  o.domain = static_cast<dds_domainid_t>(domain);
  if (sec_dir != nullptr && sec_who != nullptr) o.security = transport::security_from_dir(sec_dir, sec_who);
  o.stop = &g_dds_stop;
  g_dds_thread = std::thread([fd, o]() {
    try {
      host::stream::Link link(fd, false, "dds input");
      const transport::BridgeCounts c = transport::run_bridge(link, o);
      std::fprintf(stderr, "controller: dds input: clock samples %d, features %llu, commands %llu, invalid %llu, publishers lost %llu, "
                   "status %llu\n",
                   c.clock_samples, static_cast<unsigned long long>(c.forwarded),
                   static_cast<unsigned long long>(c.commands), static_cast<unsigned long long>(c.invalid),
                   static_cast<unsigned long long>(c.publishers_lost), static_cast<unsigned long long>(c.statuses));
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
