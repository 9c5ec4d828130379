// SPDX-License-Identifier: Apache-2.0
// The pose stream's spelling of the tracker state (see pose.h).
#include "track/pose.h"

namespace mn::track {

const char* track_state_str(TrackState s) {
  switch (s) {
    case TrackState::kTracking: return "tracking";
    case TrackState::kLost: return "lost";
  }
  return "unknown";  // a value outside the enum: never a null pointer to print
}

}  // namespace mn::track
