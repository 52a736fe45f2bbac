#include "stats.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace mhg::xr {

void writeStats(const std::string& path, const Stats& s) {
  const nlohmann::json j = {{"frames_waited", s.framesWaited},     {"frames_begun", s.framesBegun},
                            {"frames_discarded", s.framesDiscarded}, {"frames_ended", s.framesEnded},
                            {"projection_frames", s.projectionFrames}, {"images_captured", s.imagesCaptured},
                            {"haptic_pulses", s.hapticPulses},     {"errors_returned", s.errorsReturned}};
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": cannot write the runtime's stats");
}

}  // namespace mhg::xr
