// SPDX-License-Identifier: Apache-2.0
// The tracker's LOST state and the frame counters that decide when it begins and ends
// (tracker.h, step 4): a run of low-confidence frames loses the user, a run of frames
// that found every link again at its usual cost brings them back.
#pragma once

namespace mn::track {

class LostState {
 public:
  /// Frames in a row that must find every link again before the state is TRACKING.
  static constexpr int kRecoveryFrames = 2;

  bool lost() const { return lost_; }

  /// While LOST, whether this frame is searched at the usual width around the last
  /// estimate rather than widely: a frame that found every link again is being
  /// confirmed, or one that found every link's inlier share again (not yet its cost) is
  /// being refined, for up to `max_near_frames` frames.
  bool near(int max_near_frames) const { return good_frames_ > 0 || (shares_back_ && near_frames_ < max_near_frames); }

  /// A frame while TRACKING; true when it is the `lost_after`-th low one in a row, which
  /// makes the state LOST.
  bool tracked_frame(bool low, int lost_after) {
    low_frames_ = low ? low_frames_ + 1 : 0;
    if (low_frames_ < lost_after) return false;
    lost_ = true;
    good_frames_ = near_frames_ = 0;
    shares_back_ = false;
    return true;
  }

  /// A frame while LOST: whether it found every link's inlier share (`shares_back`) and
  /// cost (`costs_back`) again, and whether it was searched widely. True when it ends
  /// the loss.
  bool lost_frame(bool shares_back, bool costs_back, bool searched_widely) {
    shares_back_ = shares_back;
    good_frames_ = shares_back && costs_back ? good_frames_ + 1 : 0;
    near_frames_ = searched_widely ? 0 : near_frames_ + 1;
    if (good_frames_ < kRecoveryFrames) return false;
    lost_ = false;
    low_frames_ = 0;
    return true;
  }

  void reset() { *this = LostState{}; }

 private:
  bool lost_ = false;
  int low_frames_ = 0;        // while TRACKING: frames in a row below lost_confidence
  int good_frames_ = 0;       // while LOST: frames in a row that found every link again
  bool shares_back_ = false;  // while LOST: the last frame found every link's inlier share again
  int near_frames_ = 0;       // while LOST: frames in a row searched at the usual width
};

}  // namespace mn::track
