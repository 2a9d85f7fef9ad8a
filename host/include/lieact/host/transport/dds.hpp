#pragma once
/// Cyclone DDS transport of lieact (docs/transport.md), host only, over Cyclone's C API.
///
/// Topics (ROS 2 naming: topic /x is DDS topic rt/x, type pkg/msg/T is pkg::msg::dds_::T_):
///   rt/lieact/activation     lieact::msg::dds_::Feature_            association -> controller
///   rt/lieact/command        lieact::msg::dds_::Command_            operator / task -> controller
///   rt/lieact/status         lieact::msg::dds_::ControllerStatus_   controller -> monitors
///   rt/lieact/joint_states   sensor_msgs::msg::dds_::JointState_    controller -> anyone
///   rt/lieact/tool_pose      geometry_msgs::msg::dds_::PoseStamped_ controller -> anyone
///   rt/lieact/tool_twist     geometry_msgs::msg::dds_::TwistStamped_ controller -> anyone
///   rt/lieact/activation_be  lieact::msg::dds_::Feature_ best effort (benchmarks, loss counted)
/// QoS per topic: qos_for() below; the table is in docs/transport.md.
/// Every participant is created in a domain this library configures itself (dds_create_domain
/// with the XML of domain_xml): loopback only, no multicast, unicast discovery to 127.0.0.1,
/// and DDS Security when a Security block is given.
#include <lieact/activation/feature.hpp>
#include <lieact/wire/codec.hpp>

#include <dds/dds.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lieact.h"
#include "ros2.h"

namespace lieact::transport {

inline constexpr const char* kActivationTopic = "rt/lieact/activation";
inline constexpr const char* kActivationBestEffortTopic = "rt/lieact/activation_be";
inline constexpr const char* kCommandTopic = "rt/lieact/command";
inline constexpr const char* kStatusTopic = "rt/lieact/status";
inline constexpr const char* kJointStateTopic = "rt/lieact/joint_states";
inline constexpr const char* kToolPoseTopic = "rt/lieact/tool_pose";
inline constexpr const char* kToolTwistTopic = "rt/lieact/tool_twist";

/// DDS Security files of one participant (PEM certificates and key, S/MIME-signed XML).
struct Security {
  std::string identity_ca, identity_certificate, private_key;
  std::string permissions_ca, governance, permissions;
  std::string plugin_dir;  ///< where libdds_security_{auth,ac,crypto}.so are (Debian: libddsc0debian)
};

/// The files of identity `who` in `dir` as host/transport/make-security.sh writes them:
/// identity_ca.pem, permissions_ca.pem, governance.p7s, <who>_cert.pem, <who>_key.pem,
/// <who>_permissions.p7s; the plugin folder found at build time.
Security security_from_dir(const std::string& dir, const std::string& who);

/// The Cyclone XML of a loopback-only domain (optionally secured).
std::string domain_xml(const std::optional<Security>& sec);

enum class TopicKind : std::uint8_t { Activation, ActivationBestEffort, Command, Status, Telemetry };
/// QoS of a topic (reader and writer alike). Caller deletes with dds_delete_qos.
dds_qos_t* qos_for(TopicKind k);

/// A participant in its own configured domain. Throws std::runtime_error on failure (with
/// Cyclone's reason): an unauthorised identity fails here or at create_writer.
class Participant {
 public:
  Participant(dds_domainid_t domain, const std::optional<Security>& sec = std::nullopt);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  dds_entity_t handle() const { return pp_; }
  /// Topic handle (created once per name).
  dds_entity_t topic(const dds_topic_descriptor_t* desc, const char* name, TopicKind k);
  /// Writer / reader; negative Cyclone return codes come back as is (not thrown), so a test
  /// can see a refused writer.
  dds_entity_t writer(const dds_topic_descriptor_t* desc, const char* name, TopicKind k);
  dds_entity_t reader(const dds_topic_descriptor_t* desc, const char* name, TopicKind k);

 private:
  dds_entity_t domain_ = 0;
  dds_entity_t pp_ = 0;
  std::vector<std::pair<std::string, dds_entity_t>> topics_;
};

/// Waits until `writer` has matched at least `n` readers (or `reader` n writers); false on
/// timeout.
bool wait_matched_writer(dds_entity_t writer, std::uint32_t n, std::int64_t timeout_ns);
bool wait_matched_reader(dds_entity_t reader, std::uint32_t n, std::int64_t timeout_ns);

/// Blocks until data is available on reader or timeout; true when there is data.
bool wait_data(dds_entity_t reader, std::int64_t timeout_ns);

/// CLOCK_MONOTONIC ns (the clock of every lieact DDS stamp except the status's `time`).
std::int64_t monotonic_ns();

// ---- conversions (twists (w, v); quaternions (x, y, z, w) as geometry_msgs)

lieact_msg_dds__Feature_ to_msg(const FeatureSE3<double>& f, std::uint16_t source, std::uint32_t seq);
wire::FeatureMessage<double> from_msg(const lieact_msg_dds__Feature_& m);
lieact_msg_dds__Command_ to_msg(const wire::Command<double>& c, std::uint32_t seq);
wire::Command<double> from_msg(const lieact_msg_dds__Command_& m);

/// Status, JointState and PoseStamped of a wire status. The JointState / status sequences point
/// into `storage` (kept alive by the caller until written).
struct StatusMessages {
  lieact_msg_dds__ControllerStatus_ status{};
  sensor_msgs_msg_dds__JointState_ joints{};
  geometry_msgs_msg_dds__PoseStamped_ pose{};
  geometry_msgs_msg_dds__TwistStamped_ twist{};  ///< valid when to_msgs had a previous status
  double q[8] = {}, qd[8] = {}, effort[8] = {};
  char names[8][8] = {};
  char* name_ptrs[8] = {};
  char frame_base[8] = "base";
};
/// `previous` (optional): the status before, for the flange twist by finite difference,
/// xi = log(T_k T_{k-1}^-1) / dt (spatial, (w, v)), given at the ROS boundary as
/// angular = w and linear = the flange origin's velocity v + w x p_k, both in the base frame.
/// Returns true when the twist was filled (a previous status with an earlier time).
bool to_msgs(const wire::Status<double>& s, std::int64_t host_stamp, std::uint64_t features_received,
             StatusMessages& out, const wire::Status<double>* previous = nullptr);

}  // namespace lieact::transport
