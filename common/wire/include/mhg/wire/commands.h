#pragma once
// Commands on the wire: each command is a unary RPC of mhg.v1 whose request message carries
// the command's fields under the names the command table gives them (commands.h), so encoding
// and decoding are one walk over those fields by protobuf reflection. Included only by the
// translation units that talk gRPC.
#include <string>
#include <variant>

#include "mhg/control/commands.h"
#include "mhg/v1/motion.pb.h"

// Every command and its RPC (request v1::<Rpc>Request, reply v1::CommandReply): the client's
// call and the server's handlers are generated from this list.
#define MHG_COMMAND_RPCS(X)    \
  X(SelectCommand, Select)     \
  X(FreezeCommand, Freeze)     \
  X(OffsetCommand, Offset)     \
  X(ScaleCommand, Scale)       \
  X(TimeWarpCommand, TimeWarp) \
  X(ResetCommand, Reset)       \
  X(PlaybackCommand, Playback)

namespace mhg::wire {

// Fills `request`, which must be the command's request message (v1::<Rpc>Request).
void encodeCommand(const Command& command, google::protobuf::Message* request);

// Either the command or why the request is malformed (a choice or action missing). Ranges
// are the controller's to check, through the same validation text commands pass.
using DecodedCommand = std::variant<Command, std::string>;
DecodedCommand decodeCommand(const google::protobuf::Message& request);

}  // namespace mhg::wire
