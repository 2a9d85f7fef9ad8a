// Cyclone DDS transport (include/lieact/host/transport/dds.hpp).
#include <lieact/host/transport/dds.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <limits>

#include <cstring>
#include <ctime>
#include <stdexcept>

namespace lieact::transport {

namespace {

std::string file_uri(const std::string& path) { return "file:" + path; }

void quat_out(const SE3<double>& p, double* xyzw) {
  const Eigen::Quaterniond q(p.rotation_matrix());
  xyzw[0] = q.x();
  xyzw[1] = q.y();
  xyzw[2] = q.z();
  xyzw[3] = q.w();
}

/// A pose from the network. A quaternion whose norm is off 1 by more than 1e-3 (zero, NaN,
/// garbage) gives a non-finite pose, which every later check refuses (the wire encoder: Invalid);
/// a nearly unit one is normalised.
SE3<double> pose_in(const double* t, const double* xyzw) {
  Eigen::Quaterniond q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  const double n = q.norm();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(std::fabs(n - 1.0) <= 1e-3)) return SE3<double>(SO3<double>(), Vec3<double>(nan, nan, nan));
  q.coeffs() /= n;
  return SE3<double>(SO3<double>::from_matrix(q.toRotationMatrix()), Vec3<double>(t[0], t[1], t[2]));
}

std::runtime_error dds_error(const char* what, dds_return_t rc) {
  return std::runtime_error(std::string(what) + ": " + dds_strretcode(rc));
}

}  // namespace

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Security security_from_dir(const std::string& dir, const std::string& who) {
  Security s;
  s.identity_ca = dir + "/identity_ca.pem";
  s.permissions_ca = dir + "/permissions_ca.pem";
  s.governance = dir + "/governance.p7s";
  s.identity_certificate = dir + "/" + who + "_cert.pem";
  s.private_key = dir + "/" + who + "_key.pem";
  s.permissions = dir + "/" + who + "_permissions.p7s";
#ifdef LIEACT_DDS_SECURITY_DIR
  s.plugin_dir = LIEACT_DDS_SECURITY_DIR;
#endif
  return s;
}

std::string domain_xml(const std::optional<Security>& sec) {
  std::string x =
      "<CycloneDDS><Domain id=\"any\">"
      "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast></General>"
      "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";
  if (sec) {
    const std::string d = sec->plugin_dir.empty() ? std::string() : sec->plugin_dir + "/";
    x += "<Security><Authentication>"
         "<Library path=\"" + d + "libdds_security_auth.so\" initFunction=\"init_authentication\" "
         "finalizeFunction=\"finalize_authentication\"/>"
         "<IdentityCA>" + file_uri(sec->identity_ca) + "</IdentityCA>"
         "<IdentityCertificate>" + file_uri(sec->identity_certificate) + "</IdentityCertificate>"
         "<PrivateKey>" + file_uri(sec->private_key) + "</PrivateKey>"
         "</Authentication><AccessControl>"
         "<Library path=\"" + d + "libdds_security_ac.so\" initFunction=\"init_access_control\" "
         "finalizeFunction=\"finalize_access_control\"/>"
         "<PermissionsCA>" + file_uri(sec->permissions_ca) + "</PermissionsCA>"
         "<Governance>" + file_uri(sec->governance) + "</Governance>"
         "<Permissions>" + file_uri(sec->permissions) + "</Permissions>"
         "</AccessControl><Cryptographic>"
         "<Library path=\"" + d + "libdds_security_crypto.so\" initFunction=\"init_crypto\" "
         "finalizeFunction=\"finalize_crypto\"/>"
         "</Cryptographic></Security>";
  }
  x += "</Domain></CycloneDDS>";
  return x;
}

dds_qos_t* qos_for(TopicKind k) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  switch (k) {
    case TopicKind::Activation:
    case TopicKind::Command:
      // Nothing an operator or the association layer sends may be lost silently: reliable,
      // every sample kept until acknowledged (the writer blocks up to 100 ms when readers lag).
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(q, 4096, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      // A lost sender is noticed within 500 ms (the controller's deadman is 500 ms too).
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
      break;
    case TopicKind::ActivationBestEffort:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1024);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
      break;
    case TopicKind::Status:
    case TopicKind::Telemetry:
      // Periodic (every control period, 7.1 ms): only the newest matters; a deadline of 50 ms
      // flags a controller that stopped publishing, liveliness a vanished one.
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, k == TopicKind::Status ? 8 : 1);
      dds_qset_deadline(q, DDS_MSECS(50));
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
      break;
  }
  return q;
}

Participant::Participant(dds_domainid_t domain, const std::optional<Security>& sec) {
  const std::string xml = domain_xml(sec);
  domain_ = dds_create_domain(domain, xml.c_str());
  if (domain_ < 0 && domain_ != DDS_RETCODE_PRECONDITION_NOT_MET) throw dds_error("dds_create_domain", domain_);
  if (domain_ < 0) domain_ = 0;  // the domain exists in this process already (same config)
  pp_ = dds_create_participant(domain, nullptr, nullptr);
  if (pp_ < 0) {
    if (domain_ > 0) dds_delete(domain_);
    throw dds_error("dds_create_participant", pp_);
  }
}

Participant::~Participant() {
  dds_delete(pp_);
  if (domain_ > 0) dds_delete(domain_);
}

dds_entity_t Participant::topic(const dds_topic_descriptor_t* desc, const char* name, TopicKind k) {
  for (const auto& t : topics_)
    if (t.first == name) return t.second;
  dds_qos_t* q = qos_for(k);
  const dds_entity_t t = dds_create_topic(pp_, desc, name, q, nullptr);
  dds_delete_qos(q);
  if (t < 0) return t;
  topics_.emplace_back(name, t);
  return t;
}

dds_entity_t Participant::writer(const dds_topic_descriptor_t* desc, const char* name, TopicKind k) {
  const dds_entity_t t = topic(desc, name, k);
  if (t < 0) return t;
  dds_qos_t* q = qos_for(k);
  const dds_entity_t w = dds_create_writer(pp_, t, q, nullptr);
  dds_delete_qos(q);
  return w;
}

dds_entity_t Participant::reader(const dds_topic_descriptor_t* desc, const char* name, TopicKind k) {
  const dds_entity_t t = topic(desc, name, k);
  if (t < 0) return t;
  dds_qos_t* q = qos_for(k);
  const dds_entity_t r = dds_create_reader(pp_, t, q, nullptr);
  dds_delete_qos(q);
  return r;
}

namespace {
/// Polls `matched() >= n` every 5 ms until it holds or timeout_ns has passed.
template <class Count>
bool wait_count(Count&& matched, std::uint32_t n, std::int64_t timeout_ns) {
  const std::int64_t end = monotonic_ns() + timeout_ns;
  do {
    if (matched() >= n) return true;
    dds_sleepfor(DDS_MSECS(5));
  } while (monotonic_ns() < end);
  return false;
}
}  // namespace

bool wait_matched_writer(dds_entity_t writer, std::uint32_t n, std::int64_t timeout_ns) {
  return wait_count([writer] {
    dds_publication_matched_status_t st{};
    return dds_get_publication_matched_status(writer, &st) == DDS_RETCODE_OK ? st.current_count : 0u;
  }, n, timeout_ns);
}

bool wait_matched_reader(dds_entity_t reader, std::uint32_t n, std::int64_t timeout_ns) {
  return wait_count([reader] {
    dds_subscription_matched_status_t st{};
    return dds_get_subscription_matched_status(reader, &st) == DDS_RETCODE_OK ? st.current_count : 0u;
  }, n, timeout_ns);
}

bool wait_data(dds_entity_t reader, std::int64_t timeout_ns) {
  const dds_entity_t pp = dds_get_participant(reader);
  const dds_entity_t ws = dds_create_waitset(pp);
  const dds_entity_t rc = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, 0);
  const dds_return_t n = dds_waitset_wait(ws, nullptr, 0, timeout_ns);
  dds_delete(rc);
  dds_delete(ws);
  return n > 0;
}

lieact_msg_dds__Feature_ to_msg(const FeatureSE3<double>& f, std::uint16_t source, std::uint32_t seq) {
  lieact_msg_dds__Feature_ m{};
  m.source = source;
  m.seq = seq;
  for (int i = 0; i < 3; ++i) {
    m.w[i] = f.s(i);
    m.v[i] = f.s(3 + i);
    m.position[i] = f.p.translation()(i);
  }
  quat_out(f.p, m.orientation);
  m.t_begin = f.t.begin;
  m.t_end = f.t.end;
  m.sent = monotonic_ns();
  return m;
}

wire::FeatureMessage<double> from_msg(const lieact_msg_dds__Feature_& m) {
  wire::FeatureMessage<double> f;
  f.source = m.source;
  for (int i = 0; i < 3; ++i) {
    f.feature.s(i) = m.w[i];
    f.feature.s(3 + i) = m.v[i];
  }
  f.feature.p = pose_in(m.position, m.orientation);
  f.feature.t = TimeSpan{m.t_begin, m.t_end};
  return f;
}

lieact_msg_dds__Command_ to_msg(const wire::Command<double>& c, std::uint32_t seq) {
  lieact_msg_dds__Command_ m{};
  m.kind = static_cast<std::uint8_t>(c.kind);
  m.seq = seq;
  m.stamp = c.stamp;
  for (int i = 0; i < 3; ++i) m.target_position[i] = c.target.translation()(i);
  quat_out(c.target, m.target_orientation);
  for (int i = 0; i < 6; ++i) m.increment[i] = c.increment(i);
  m.frame = static_cast<std::uint8_t>(c.frame);
  m.gripper[0] = c.gripper_width;
  m.gripper[1] = c.gripper_speed;
  m.gripper[2] = c.gripper_force;
  return m;
}

wire::Command<double> from_msg(const lieact_msg_dds__Command_& m) {
  wire::Command<double> c;
  c.kind = static_cast<wire::CommandKind>(m.kind);
  c.stamp = m.stamp;
  c.target = pose_in(m.target_position, m.target_orientation);
  for (int i = 0; i < 6; ++i) c.increment(i) = m.increment[i];
  c.frame = m.frame == 1 ? wire::IncrementFrame::Tool : wire::IncrementFrame::Base;
  c.gripper_width = m.gripper[0];
  c.gripper_speed = m.gripper[1];
  c.gripper_force = m.gripper[2];
  return c;
}

bool to_msgs(const wire::Status<double>& s, std::int64_t host_stamp, std::uint64_t features_received,
             StatusMessages& out, const wire::Status<double>* previous) {
  const std::uint32_t n = s.joint_count <= 8 ? s.joint_count : 8u;
  for (std::uint32_t i = 0; i < n; ++i) {
    out.q[i] = s.q[i];
    out.qd[i] = s.qd[i];
    out.effort[i] = 0.0;
    std::snprintf(out.names[i], sizeof out.names[i], "joint%u", i + 1);
    out.name_ptrs[i] = out.names[i];
  }
  lieact_msg_dds__ControllerStatus_& st = out.status;
  st.time = s.time;
  st.state = static_cast<std::uint8_t>(s.state);
  st.faults = s.faults;
  st.q = {8, n, out.q, false};
  st.qd = {8, n, out.qd, false};
  for (int i = 0; i < 3; ++i) st.flange_position[i] = s.pose.translation()(i);
  quat_out(s.pose, st.flange_orientation);
  st.rejected = s.rejected;
  st.inbox_dropped = s.inbox_dropped;
  st.link_errors = s.link_errors;
  st.last_sequence = s.last_sequence;
  st.features_received = features_received;
  builtin_interfaces_msg_dds__Time_ stamp{static_cast<std::int32_t>(host_stamp / 1'000'000'000),
                                          static_cast<std::uint32_t>(host_stamp % 1'000'000'000)};
  out.joints.header.stamp = stamp;
  out.joints.header.frame_id = out.frame_base;
  out.joints.name = {n, n, out.name_ptrs, false};
  out.joints.position = {n, n, out.q, false};
  out.joints.velocity = {n, n, out.qd, false};
  out.joints.effort = {n, n, out.effort, false};
  out.pose.header.stamp = stamp;
  out.pose.header.frame_id = out.frame_base;
  out.pose.pose.position = {s.pose.translation()(0), s.pose.translation()(1), s.pose.translation()(2)};
  double xyzw[4];
  quat_out(s.pose, xyzw);
  out.pose.pose.orientation = {xyzw[0], xyzw[1], xyzw[2], xyzw[3]};
  if (previous == nullptr || !(s.time > previous->time)) return false;
  const double dt = 1e-9 * static_cast<double>(s.time - previous->time);
  const Twist<double> xi = (s.pose * previous->pose.inverse()).log() / dt;
  const Vec3<double> w = xi.head<3>();
  const Vec3<double> v = xi.tail<3>() + w.cross(s.pose.translation());
  out.twist.header = out.pose.header;
  out.twist.twist.angular = {w(0), w(1), w(2)};
  out.twist.twist.linear = {v(0), v(1), v(2)};
  return true;
}

}  // namespace lieact::transport
