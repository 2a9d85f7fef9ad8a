// lieact_dds_bench: one-way latency and sustained rate of activation features over DDS
// (tests/bench/run-dds-bench.sh runs it beside ddsperf). Two processes:
//   lieact_dds_bench sub --domain <d> --count <n> [--waitset | --poll] [--best-effort] [--secure <dir> <who>]
//   lieact_dds_bench pub --domain <d> --count <n> --rate <per s> [--spin] [--best-effort] [--secure <dir> <who>]
//   lieact_dds_bench pong | ping --domain <d> --count <n> [--rate <per s>]   (round trip and its hops)
//   lieact_dds_bench xml [--secure <dir> <who>]   (the Cyclone XML of lieact's domain, for ddsperf)
//   lieact_dds_bench status-pub | status-sub --domain <d> --count <n> [--timeout <s>] [--secure <dir> <who>]
// The subscriber takes every sample as it arrives: by default in Cyclone's receive thread (a
// data_available listener, as the bridge and lieact_controller --dds do), with --waitset in its
// own thread woken by a waitset, with --poll by polling. It reports received, lost (sequence
// gaps and the tail), reordered, the one-way latency (take - sent, both CLOCK_MONOTONIC of this
// host) p50 / p99 / max, and the CPU time per feature (its own process). Exit 1 when a reliable
// run lost a sample. The publisher writes at --rate on absolute deadlines, sleeping most of
// each gap and spinning its last 0.2 ms; --spin spins the whole gap (its CPU never idles).
// Exit status: 0 done, 1 a reliable run lost a sample, 2 usage error, 3 DDS refused the
// participant or an entity, 4 no peer matched (lieact_dds_bench --help).
#include <lieact/host/cli.hpp>
#include <lieact/host/transport/dds.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace tr = lieact::transport;

namespace {

double cpu_s() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Until CLOCK_MONOTONIC `due`: sleeps most of a long gap and spins the rest (all of it: spin).
void wait_until(std::int64_t due, bool spin) {
  for (std::int64_t left = due - tr::monotonic_ns(); left > 0; left = due - tr::monotonic_ns())
    if (left > 300'000 && !spin) dds_sleepfor(left - 200'000);
}

double quantile_us(const std::vector<std::int64_t>& sorted, double f) {
  return sorted.empty() ? 0.0 : 1e-3 * static_cast<double>(sorted[static_cast<std::size_t>(f * static_cast<double>(sorted.size() - 1))]);
}

/// What the subscriber counts, fed from Cyclone's receive thread (listener) or its own
/// thread (waitset, polling).
struct SubState {
  std::mutex lock;
  std::vector<std::int64_t> lat;
  std::uint64_t received = 0, reordered = 0, gaps = 0;
  std::uint32_t last = 0;

  /// Takes every sample now in `r`, stamped at the take.
  void take(dds_entity_t r) {
    const std::lock_guard<std::mutex> g(lock);
    for (;;) {
      void* p[256] = {nullptr};
      dds_sample_info_t in[256];
      const dds_return_t n = dds_take(r, p, in, 256, 256);
      if (n <= 0) return;
      const std::int64_t now = tr::monotonic_ns();
      for (dds_return_t k = 0; k < n; ++k) {
        if (!in[k].valid_data) continue;
        const auto* m = static_cast<const lieact_msg_dds__Feature_*>(p[k]);
        lat.push_back(now - m->sent);
        if (received > 0 && m->seq <= last) ++reordered;
        else if (received > 0 && m->seq != last + 1) gaps += m->seq - last - 1;
        if (m->seq > last) last = m->seq;
        ++received;
      }
      dds_return_loan(r, p, n);
      if (n < 256) return;
    }
  }
  std::uint64_t count() {
    const std::lock_guard<std::mutex> g(lock);
    return received;
  }
};

void on_data(dds_entity_t r, void* arg) { static_cast<SubState*>(arg)->take(r); }

enum class Delivery : std::uint8_t { Listener, Waitset, Poll };

int run_sub(tr::Participant& pp, tr::TopicKind kind, const char* topic, std::uint64_t count, double timeout_s, Delivery how) {
  SubState st;
  st.lat.reserve(count);
  const dds_entity_t t = pp.topic(&lieact_msg_dds__Feature__desc, topic, kind);
  dds_qos_t* q = tr::qos_for(kind);
  dds_listener_t* l = nullptr;
  if (how == Delivery::Listener) {
    l = dds_create_listener(&st);
    dds_lset_data_available(l, on_data);
  }
  const dds_entity_t r = t < 0 ? t : dds_create_reader(pp.handle(), t, q, l);
  dds_delete_qos(q);
  if (l != nullptr) dds_delete_listener(l);
  if (r < 0) {
    std::fprintf(stderr, "bench sub: reader refused: %s\n", dds_strretcode(r));
    return 3;
  }
  std::printf("bench sub: ready\n");
  std::fflush(stdout);
  const dds_entity_t ws = dds_create_waitset(pp.handle());
  const dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, 0);
  const double c0 = cpu_s();
  std::int64_t idle_since = tr::monotonic_ns();
  std::uint64_t seen = 0;
  const auto timeout = static_cast<std::int64_t>(timeout_s * 1e9);
  for (;;) {
    if (how == Delivery::Listener) dds_sleepfor(DDS_MSECS(20));
    else if (how == Delivery::Waitset) {
      if (dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(200)) > 0) st.take(r);
    } else {
      st.take(r);
    }
    const std::uint64_t n = st.count();
    if (n >= count) break;
    if (n != seen) {
      seen = n;
      idle_since = tr::monotonic_ns();
    } else if (tr::monotonic_ns() - idle_since > timeout) {
      break;
    }
  }
  const double cpu = cpu_s() - c0;
  dds_set_listener(r, nullptr);
  dds_delete(rc);
  dds_delete(ws);
  const std::lock_guard<std::mutex> g(st.lock);
  std::vector<std::int64_t>& lat = st.lat;
  std::sort(lat.begin(), lat.end());
  auto quant = [&](double f) { return quantile_us(lat, f); };
  const std::uint64_t received = st.received;
  const std::uint64_t lost = count > received ? count - received : 0;
  std::printf("bench sub: received %llu of %llu, lost %llu (gaps %llu), reordered %llu\n",
              static_cast<unsigned long long>(received), static_cast<unsigned long long>(count),
              static_cast<unsigned long long>(lost), static_cast<unsigned long long>(st.gaps),
              static_cast<unsigned long long>(st.reordered));
  std::printf("bench sub: one-way latency us p50 %.1f p99 %.1f max %.1f\n", quant(0.5), quant(0.99), quant(1.0));
  std::printf("bench sub: cpu per feature us %.2f\n", received ? 1e6 * cpu / static_cast<double>(received) : 0.0);
  return kind == tr::TopicKind::Activation && lost != 0 ? 1 : 0;
}

constexpr const char* kEchoTopic = "rt/lieact/bench_echo";

/// pong: every feature on the activation topic goes back on the echo topic from the listener
/// (Cyclone's receive thread), its t_begin replaced by the pong's receive time.
struct Pong {
  dds_entity_t echo = 0;
  std::atomic<std::uint64_t> echoed{0};
};
void on_ping(dds_entity_t r, void* arg) {
  auto* pong = static_cast<Pong*>(arg);
  void* p[16] = {nullptr};
  dds_sample_info_t in[16];
  const dds_return_t n = dds_take(r, p, in, 16, 16);
  const std::int64_t now = tr::monotonic_ns();
  for (dds_return_t k = 0; k < n; ++k) {
    if (!in[k].valid_data) continue;
    lieact_msg_dds__Feature_ m = *static_cast<const lieact_msg_dds__Feature_*>(p[k]);
    m.t_begin = now;
    dds_write(pong->echo, &m);
    pong->echoed.fetch_add(1);
  }
  if (n > 0) dds_return_loan(r, p, n);
}

int run_pong(tr::Participant& pp, std::uint64_t count, double timeout_s) {
  Pong pong;
  pong.echo = pp.writer(&lieact_msg_dds__Feature__desc, kEchoTopic, tr::TopicKind::Activation);
  const dds_entity_t t = pp.topic(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
  dds_listener_t* l = dds_create_listener(&pong);
  dds_lset_data_available(l, on_ping);
  dds_qos_t* q = tr::qos_for(tr::TopicKind::Activation);
  const dds_entity_t r = pong.echo < 0 || t < 0 ? -1 : dds_create_reader(pp.handle(), t, q, l);
  dds_delete_qos(q);
  dds_delete_listener(l);
  if (r < 0) {
    std::fprintf(stderr, "bench pong: entities refused\n");
    return 3;
  }
  std::printf("bench sub: ready\n");
  std::fflush(stdout);
  std::uint64_t seen = 0;
  std::int64_t idle_since = tr::monotonic_ns();
  while (pong.echoed.load() < count) {
    dds_sleepfor(DDS_MSECS(20));
    if (pong.echoed.load() != seen) {
      seen = pong.echoed.load();
      idle_since = tr::monotonic_ns();
    } else if (tr::monotonic_ns() - idle_since > static_cast<std::int64_t>(timeout_s * 1e9)) {
      break;
    }
  }
  dds_sleepfor(DDS_MSECS(300));  // the last echoes acknowledged
  dds_set_listener(r, nullptr);
  std::printf("bench pong: echoed %llu\n", static_cast<unsigned long long>(pong.echoed.load()));
  return 0;
}

/// ping: a feature at `rate`, then waits for its echo on a waitset (as ddsperf's "ping
/// waitset"); reports the round trip and its two hops (ping -> pong, pong -> ping: the pong's
/// receive stamp in the echo's t_begin), all CLOCK_MONOTONIC of this host.
int run_ping(tr::Participant& pp, std::uint64_t count, double rate, double timeout_s) {
  const dds_entity_t w = pp.writer(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
  const dds_entity_t r = pp.reader(&lieact_msg_dds__Feature__desc, kEchoTopic, tr::TopicKind::Activation);
  const auto wait = static_cast<std::int64_t>(timeout_s * 1e9);
  if (w < 0 || r < 0 || !tr::wait_matched_writer(w, 1, wait) || !tr::wait_matched_reader(r, 1, wait)) {
    std::fprintf(stderr, "bench ping: no pong\n");
    return 4;
  }
  dds_sleepfor(DDS_MSECS(200));
  const dds_entity_t ws = dds_create_waitset(pp.handle());
  const dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, 0);
  std::vector<std::int64_t> rtt, hop1, hop2;
  lieact::FeatureSE3<double> f;
  const std::int64_t start = tr::monotonic_ns();
  const double period = 1e9 / rate;
  for (std::uint64_t i = 0; i < count; ++i) {
    wait_until(start + static_cast<std::int64_t>(static_cast<double>(i) * period), false);
    const lieact_msg_dds__Feature_ m = tr::to_msg(f, 1, static_cast<std::uint32_t>(i + 1));
    if (dds_write(w, &m) != DDS_RETCODE_OK) continue;
    for (bool got = false; !got;) {
      if (dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100)) <= 0) break;
      void* p[16] = {nullptr};
      dds_sample_info_t in[16];
      const dds_return_t n = dds_take(r, p, in, 16, 16);
      const std::int64_t now = tr::monotonic_ns();
      for (dds_return_t k = 0; k < n; ++k) {
        const auto* e = static_cast<const lieact_msg_dds__Feature_*>(p[k]);
        if (!in[k].valid_data || e->seq != m.seq) continue;
        got = true;
        rtt.push_back(now - e->sent);
        hop1.push_back(e->t_begin - e->sent);
        hop2.push_back(now - e->t_begin);
      }
      if (n > 0) dds_return_loan(r, p, n);
    }
  }
  dds_delete(rc);
  dds_delete(ws);
  for (auto* v : {&rtt, &hop1, &hop2}) std::sort(v->begin(), v->end());
  std::printf("bench ping: %zu of %llu echoed; round trip us p50 %.1f p99 %.1f max %.1f (half %.1f); "
              "ping -> pong p50 %.1f, pong -> ping p50 %.1f\n",
              rtt.size(), static_cast<unsigned long long>(count), quantile_us(rtt, 0.5), quantile_us(rtt, 0.99),
              quantile_us(rtt, 1.0), 0.5 * quantile_us(rtt, 0.5), quantile_us(hop1, 0.5), quantile_us(hop2, 0.5));
  return rtt.size() == count ? 0 : 1;
}

int run_pub(tr::Participant& pp, tr::TopicKind kind, const char* topic, std::uint64_t count, double rate, double timeout_s,
            bool spin) {
  const dds_entity_t w = pp.writer(&lieact_msg_dds__Feature__desc, topic, kind);
  if (w < 0) {
    std::fprintf(stderr, "bench pub: writer refused: %s\n", dds_strretcode(w));
    return 3;
  }
  if (!tr::wait_matched_writer(w, 1, static_cast<std::int64_t>(timeout_s * 1e9))) {
    std::fprintf(stderr, "bench pub: no subscriber\n");
    return 4;
  }
  dds_sleepfor(DDS_MSECS(200));  // let the reader's side match the writer too
  lieact::FeatureSE3<double> f;
  f.s << 0.001, 0, 0, 0.0005, 0, 0;
  const double c0 = cpu_s();
  const std::int64_t start = tr::monotonic_ns();
  const double period = 1e9 / rate;
  std::uint64_t failed = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::int64_t due = start + static_cast<std::int64_t>(static_cast<double>(i) * period);
    wait_until(due, spin);
    f.t = lieact::TimeSpan::at(due);
    const lieact_msg_dds__Feature_ m = tr::to_msg(f, 1, static_cast<std::uint32_t>(i + 1));
    if (dds_write(w, &m) != DDS_RETCODE_OK) ++failed;
  }
  const double secs = 1e-9 * static_cast<double>(tr::monotonic_ns() - start);
  std::printf("bench pub: wrote %llu in %.3f s (%.0f/s), write failures %llu, cpu per feature us %.2f\n",
              static_cast<unsigned long long>(count), secs, static_cast<double>(count) / secs,
              static_cast<unsigned long long>(failed), 1e6 * (cpu_s() - c0) / static_cast<double>(count));
  dds_sleepfor(DDS_MSECS(500));  // reliable: let the last samples be acknowledged
  return failed == 0 ? 0 : 1;
}

/// Status topic (the security test: who may publish and who may read the controller status).
int run_status(tr::Participant& pp, bool publish, std::uint64_t count, double timeout_s) {
  if (publish) {
    const dds_entity_t w = pp.writer(&lieact_msg_dds__ControllerStatus__desc, tr::kStatusTopic, tr::TopicKind::Status);
    if (w < 0) {
      std::fprintf(stderr, "bench status-pub: writer refused: %s\n", dds_strretcode(w));
      return 3;
    }
    if (!tr::wait_matched_writer(w, 1, static_cast<std::int64_t>(timeout_s * 1e9))) {
      std::fprintf(stderr, "bench status-pub: no subscriber\n");
      return 4;
    }
    dds_sleepfor(DDS_MSECS(200));
    lieact::wire::Status<double> st;
    st.joint_count = 6;
    tr::StatusMessages m;
    for (std::uint64_t i = 0; i < count; ++i) {
      st.time = static_cast<lieact::TimeNs>(i);
      tr::to_msgs(st, tr::monotonic_ns(), 0, m);
      dds_write(w, &m.status);
      dds_sleepfor(DDS_MSECS(5));
    }
    std::printf("bench status-pub: wrote %llu\n", static_cast<unsigned long long>(count));
    dds_sleepfor(DDS_MSECS(300));
    return 0;
  }
  const dds_entity_t r = pp.reader(&lieact_msg_dds__ControllerStatus__desc, tr::kStatusTopic, tr::TopicKind::Status);
  if (r < 0) {
    std::fprintf(stderr, "bench status-sub: reader refused: %s\n", dds_strretcode(r));
    return 3;
  }
  std::printf("bench sub: ready\n");
  std::fflush(stdout);
  std::uint64_t received = 0;
  const std::int64_t end = tr::monotonic_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  while (received < count && tr::monotonic_ns() < end) {
    if (!tr::wait_data(r, DDS_MSECS(100))) continue;
    void* p[64] = {nullptr};
    dds_sample_info_t in[64];
    const dds_return_t n = dds_take(r, p, in, 64, 64);
    for (dds_return_t k = 0; k < n; ++k)
      if (in[k].valid_data) ++received;
    if (n > 0) dds_return_loan(r, p, n);
  }
  std::printf("bench status-sub: received %llu of %llu\n", static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(count));
  return 0;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  namespace cli = lieact::host::cli;
  std::string mode;
  long long domain = 0;
  std::uint64_t count = 1000;
  double rate = 1000, timeout = 5;
  bool best_effort = false, poll = false, waitset = false, spin = false;
  std::vector<std::string> secure;
  cli::App app("lieact_dds_bench",
               "One-way latency and sustained rate of activation features over DDS (tests/bench/run-dds-bench.sh).\n"
               "sub: takes every sample as it arrives (a data_available listener; --waitset, --poll) and reports received,\n"
               "lost, reordered, the one-way latency p50/p99/max and the CPU time per feature. pub: writes at a rate (--rate)\n"
               "on absolute deadlines. ping/pong: the round trip and its hops. xml: the Cyclone XML of lieact's domain (for\n"
               "ddsperf). status-pub/status-sub: the controller status topic (the DDS Security test).",
               {{0, "the run was done"},
                {1, "a reliable run lost a sample (sub), or writes failed (pub)"},
                {3, "DDS refused the participant, a reader or a writer (DDS Security), in one line"},
                {4, "no peer matched within --timeout (no subscriber, no pong)"}});
  app.add_option("mode", mode, "what to run")->required()->check(cli::one_of({"sub", "pub", "ping", "pong", "xml", "status-pub", "status-sub"}));
  app.add_option("--domain", domain, "the DDS domain")->capture_default_str()->transform(cli::dds_domain());
  app.add_option("--count", count, "features (or status samples) to send or wait for")->capture_default_str()->transform(cli::count());
  app.add_option("--rate", rate, "features per second (pub, ping)")->capture_default_str()->check(cli::real(1e-3, 1e6));
  app.add_option("--timeout", timeout, "waiting for a match, and the idle time that ends a reader, s")
      ->capture_default_str()
      ->check(cli::real(0, 3600));
  app.add_flag("--best-effort", best_effort, "the best-effort activation topic (loss allowed)");
  CLI::Option* w = app.add_flag("--waitset", waitset, "sub: take in its own thread woken by a waitset (default: the listener)");
  app.add_flag("--poll", poll, "sub: take by polling")->excludes(w);
  app.add_flag("--spin", spin, "pub: spin the whole gap between writes (its CPU never idles)");
  app.add_option("--secure", secure, "DDS Security: the folder of the governance, permissions and certificates, and the identity")
      ->expected(2)
      ->type_name("<dir> <identity>");
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  const Delivery how = poll ? Delivery::Poll : waitset ? Delivery::Waitset : Delivery::Listener;
  std::optional<tr::Security> sec;
  if (!secure.empty()) sec = tr::security_from_dir(secure[0], secure[1]);
  if (mode == "xml") {
    std::printf("%s\n", tr::domain_xml(sec).c_str());
    return 0;
  }
  try {
    tr::Participant pp(static_cast<dds_domainid_t>(domain), sec);
    const tr::TopicKind kind = best_effort ? tr::TopicKind::ActivationBestEffort : tr::TopicKind::Activation;
    const char* topic = best_effort ? tr::kActivationBestEffortTopic : tr::kActivationTopic;
    if (mode == "sub") return run_sub(pp, kind, topic, count, timeout, how);
    if (mode == "status-pub" || mode == "status-sub") return run_status(pp, mode == "status-pub", count, timeout);
    if (mode == "pub") return run_pub(pp, kind, topic, count, rate, timeout, spin);
    if (mode == "ping") return run_ping(pp, count, rate, timeout);
    return run_pong(pp, count, timeout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lieact_dds_bench: %s\n", e.what());
    return lieact::host::kExitError;
  }
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_dds_bench", [&] { return tool_main(argc, argv); });
}
