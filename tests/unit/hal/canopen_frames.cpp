/// CANopen frame layer against the CiA 301 / CiA 402 layouts: the bytes each encoder writes,
/// the COB-IDs of the predefined connection set, and every decoder refusing malformed frames
/// with its reason.
#include <lieact/hal/canopen/cia402.hpp>
#include <lieact/hal/canopen/frames.hpp>
#include <lieact_test/test.hpp>

using namespace lieact::hal;
using namespace lieact::hal::canopen;

namespace {

bool bytes(const CanFrame& f, std::uint32_t id, std::initializer_list<int> b) {
  if (f.id != id || f.extended || f.remote || f.dlc != b.size()) return false;
  std::size_t k = 0;
  for (const int v : b)
    if (f.data[k++] != static_cast<std::uint8_t>(v)) return false;
  return true;
}

}  // namespace

LIEACT_TEST(canopen_cob_ids_predefined_connection_set) {
  // CiA 301 table 34 (node 0x05).
  LIEACT_CHECK(cob_emcy(5) == 0x085 && cob_tpdo(1, 5) == 0x185 && cob_rpdo(1, 5) == 0x205);
  LIEACT_CHECK(cob_tpdo(2, 5) == 0x285 && cob_rpdo(2, 5) == 0x305 && cob_tpdo(3, 5) == 0x385);
  LIEACT_CHECK(cob_rpdo(3, 5) == 0x405 && cob_tpdo(4, 5) == 0x485 && cob_rpdo(4, 5) == 0x505);
  LIEACT_CHECK(cob_sdo_tx(5) == 0x585 && cob_sdo_rx(5) == 0x605 && cob_heartbeat(5) == 0x705);
  LIEACT_CHECK(classify(0x000).function == Function::Nmt && classify(0x080).function == Function::Sync);
  LIEACT_CHECK(classify(0x08A).function == Function::Emcy && classify(0x08A).node == 10);
  LIEACT_CHECK(classify(0x4FF).function == Function::Tpdo4 && classify(0x4FF).node == 127);
  LIEACT_CHECK(classify(0x47F).function == Function::Rpdo3);
  LIEACT_CHECK(classify(0x5A0).function == Function::SdoTx && classify(0x620).function == Function::SdoRx);
  LIEACT_CHECK(classify(0x77F).function == Function::Heartbeat);
  LIEACT_CHECK(classify(0x700).function == Function::Other);  // node 0 is not a node
  LIEACT_CHECK(classify(0x7E5).function == Function::Other);  // LSS range
  LIEACT_CHECK(classify(0x800).function == Function::Other);  // not 11-bit
  LIEACT_CHECK(node_id_valid(1) && node_id_valid(127) && !node_id_valid(0) && !node_id_valid(128));
}

LIEACT_TEST(canopen_nmt_bytes_and_refusals) {
  LIEACT_CHECK(bytes(encode_nmt(NmtCommand::Start, 3), 0x000, {0x01, 0x03}));
  LIEACT_CHECK(bytes(encode_nmt(NmtCommand::Stop, 3), 0x000, {0x02, 0x03}));
  LIEACT_CHECK(bytes(encode_nmt(NmtCommand::PreOperational, 0), 0x000, {0x80, 0x00}));
  LIEACT_CHECK(bytes(encode_nmt(NmtCommand::ResetNode, 127), 0x000, {0x81, 0x7F}));
  LIEACT_CHECK(bytes(encode_nmt(NmtCommand::ResetCommunication, 1), 0x000, {0x82, 0x01}));
  NmtCommand c{};
  std::uint8_t node = 0;
  CanFrame f = encode_nmt(NmtCommand::ResetNode, 9);
  LIEACT_CHECK(decode_nmt(f, c, node) == FrameError::None && c == NmtCommand::ResetNode && node == 9);
  f.dlc = 1;
  LIEACT_CHECK(decode_nmt(f, c, node) == FrameError::WrongLength);
  f = encode_nmt(NmtCommand::Start, 9);
  f.data[0] = 0x03;
  LIEACT_CHECK(decode_nmt(f, c, node) == FrameError::BadValue);
  f = encode_nmt(NmtCommand::Start, 9);
  f.data[1] = 0x80;
  LIEACT_CHECK(decode_nmt(f, c, node) == FrameError::BadNode);
  f = encode_nmt(NmtCommand::Start, 9);
  f.remote = true;
  LIEACT_CHECK(decode_nmt(f, c, node) == FrameError::Remote);
  f = encode_nmt(NmtCommand::Start, 9);
  f.extended = true;
  LIEACT_CHECK(decode_nmt(f, c, node) == FrameError::Extended);
}

LIEACT_TEST(canopen_heartbeat_sync_emcy_bytes_and_refusals) {
  LIEACT_CHECK(bytes(encode_heartbeat(4, NmtState::BootUp), 0x704, {0x00}));
  LIEACT_CHECK(bytes(encode_heartbeat(4, NmtState::Stopped), 0x704, {0x04}));
  LIEACT_CHECK(bytes(encode_heartbeat(4, NmtState::Operational), 0x704, {0x05}));
  LIEACT_CHECK(bytes(encode_heartbeat(4, NmtState::PreOperational), 0x704, {0x7F}));
  NmtState s{};
  CanFrame f = encode_heartbeat(4, NmtState::Operational);
  LIEACT_CHECK(decode_heartbeat(f, 4, s) == FrameError::None && s == NmtState::Operational);
  LIEACT_CHECK(decode_heartbeat(f, 5, s) == FrameError::WrongId);
  f.data[0] = 0x85;  // toggle bit set: node guarding, not heartbeat
  LIEACT_CHECK(decode_heartbeat(f, 4, s) == FrameError::BadValue);
  f.data[0] = 0x05;
  f.dlc = 2;
  LIEACT_CHECK(decode_heartbeat(f, 4, s) == FrameError::WrongLength);

  LIEACT_CHECK(bytes(encode_sync(), 0x080, {}));
  std::uint8_t counter = 9;
  f = encode_sync();
  LIEACT_CHECK(decode_sync(f, counter) == FrameError::None && counter == 0);
  f.dlc = 1;
  f.data[0] = 240;
  LIEACT_CHECK(decode_sync(f, counter) == FrameError::None && counter == 240);
  f.data[0] = 0;
  LIEACT_CHECK(decode_sync(f, counter) == FrameError::BadValue);
  f.dlc = 2;
  LIEACT_CHECK(decode_sync(f, counter) == FrameError::WrongLength);

  Emcy e{};
  e.code = 0x8130;  // life guard / heartbeat error
  e.error_register = 0x11;
  e.manufacturer = {1, 2, 3, 4, 5};
  f = encode_emcy(7, e);
  LIEACT_CHECK(bytes(f, 0x087, {0x30, 0x81, 0x11, 1, 2, 3, 4, 5}));
  Emcy d{};
  LIEACT_CHECK(decode_emcy(f, 7, d) == FrameError::None && d.code == 0x8130 && d.error_register == 0x11 &&
               d.manufacturer[4] == 5);
  f.data[2] = 0x10;  // an error without the generic bit of 0x1001
  LIEACT_CHECK(decode_emcy(f, 7, d) == FrameError::BadValue);
  f = encode_emcy(7, Emcy{});  // error reset: any register
  LIEACT_CHECK(decode_emcy(f, 7, d) == FrameError::None && d.code == 0);
  f.dlc = 7;
  LIEACT_CHECK(decode_emcy(f, 7, d) == FrameError::WrongLength);
  for (int k = 0; k < static_cast<int>(FrameError::Count); ++k)
    LIEACT_CHECK(to_string(static_cast<FrameError>(k))[0] != '?');
}

LIEACT_TEST(canopen_sdo_command_bytes) {
  // CiA 301 7.2.4.3: expedited download with size indicated: 0x23/0x27/0x2B/0x2F for 4/3/2/1.
  LIEACT_CHECK(sdo::expedited_download_cmd(4) == 0x23 && sdo::expedited_download_cmd(3) == 0x27);
  LIEACT_CHECK(sdo::expedited_download_cmd(2) == 0x2B && sdo::expedited_download_cmd(1) == 0x2F);
  LIEACT_CHECK(sdo::expedited_upload_cmd(4) == 0x43 && sdo::expedited_upload_cmd(3) == 0x47);
  LIEACT_CHECK(sdo::expedited_upload_cmd(2) == 0x4B && sdo::expedited_upload_cmd(1) == 0x4F);
  // Write 0x6040:00 = 0x000F (2 bytes) to node 2: 605#2B40600F000000... data LE.
  LIEACT_CHECK(bytes(sdo::frame(cob_sdo_rx(2), 0x2B, 0x6040, 0, 0x000F), 0x602, {0x2B, 0x40, 0x60, 0x00, 0x0F, 0, 0, 0}));
  LIEACT_CHECK(bytes(sdo::abort_frame(cob_sdo_tx(2), 0x1234, 5, sdo::kAbortNoObject), 0x582,
                     {0x80, 0x34, 0x12, 0x05, 0x00, 0x00, 0x02, 0x06}));
  // PDO mapping entry: 0x6041:00, 16 bit = 0x60410010.
  LIEACT_CHECK(pdo_map_entry(0x6041, 0, 16) == 0x60410010u && pdo_map_entry(0x607A, 0, 32) == 0x607A0020u);
}

LIEACT_TEST(canopen_cia402_state_words) {
  using namespace cia402;
  // CiA 402 statusword table (sw & 0x4F / sw & 0x6F).
  LIEACT_CHECK(decode_state(0x0000) == State::NotReadyToSwitchOn);
  LIEACT_CHECK(decode_state(0x0040) == State::SwitchOnDisabled);
  LIEACT_CHECK(decode_state(0x0021) == State::ReadyToSwitchOn);
  LIEACT_CHECK(decode_state(0x0023) == State::SwitchedOn);
  LIEACT_CHECK(decode_state(0x0027) == State::OperationEnabled);
  LIEACT_CHECK(decode_state(0x0007) == State::QuickStopActive);
  LIEACT_CHECK(decode_state(0x000F) == State::FaultReactionActive);
  LIEACT_CHECK(decode_state(0x0008) == State::Fault);
  LIEACT_CHECK(decode_state(0x1637) == State::OperationEnabled);  // with bits 4, 9, 10, 12
  for (int s = 0; s < static_cast<int>(State::Unknown); ++s)
    LIEACT_CHECK(decode_state(encode_state(static_cast<State>(s))) == static_cast<State>(s));
  // Controlword commands (CiA 402 table).
  LIEACT_CHECK(decode_command(0x06) == Command::Shutdown && decode_command(0x07) == Command::SwitchOn);
  LIEACT_CHECK(decode_command(0x0F) == Command::EnableOperation && decode_command(0x00) == Command::DisableVoltage);
  LIEACT_CHECK(decode_command(0x02) == Command::QuickStop && decode_command(0x1F) == Command::EnableOperation);
  LIEACT_CHECK(decode_command(0x0E) == Command::Shutdown);  // bit 0 clear: shutdown regardless of bit 3
}
