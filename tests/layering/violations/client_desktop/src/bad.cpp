#include "mhg/v1/motion.grpc.pb.h"  // the desktop client talks through the session
