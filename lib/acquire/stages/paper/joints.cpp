// SPDX-License-Identifier: Apache-2.0
// Affine joints, kinematic tree, assemble model and require joints (paper Sect. 4): a
// joint candidate for every pair of links (Eq. 12-21), the maximum spanning tree of their
// confidences pruned, and the model the tracker reads.
#include <chrono>
#include <cmath>

#include "acquire/stages/state.h"

namespace mn::acquire::stages {

bool affine_joints(AcquireState& s) {
  for (const Link& l : s.r.links) {
    s.motions.push_back(l.motion);
    s.shapes.push_back(l.shape);
  }
  s.r.candidates = all_joint_candidates(s.motions, s.shapes, s.o.joint);
  return true;
}

bool kinematic_tree(AcquireState& s) {
  s.tree = build_tree(static_cast<int>(s.r.links.size()), s.r.candidates, s.o.tree, 0);
  return true;
}

bool assemble_model(AcquireState& s) {
  Model& m = s.r.model;
  m.width = s.w.width();
  m.height = s.w.height();
  m.reference_frame = s.w.first_index + s.ref;
  for (std::size_t i = 0; i < s.r.links.size(); ++i) {
    const Link& l = s.r.links[i];
    ModelLink ml;
    ml.id = static_cast<int>(i);
    ml.parent = s.tree.parent[i];
    ml.bbox = l.bbox;
    ml.centroid = l.shape.mean;
    ml.area = l.shape.area;
    ml.texture = "link" + std::to_string(i) + ".png";
    m.links.push_back(ml);
    s.r.textures.push_back(l.texture);
  }
  // Confidence relative to the best possible (d = 0 on both supports' centres), so 1 is perfect.
  const double best_log = -std::log(s.o.joint.a_d) - 2.0 * std::log(s.o.joint.a_s);
  for (const JointCandidate& j : s.tree.joints)
    m.joints.push_back({j.a, j.b, j.position, std::exp(j.log_confidence - best_log), j.coincidence_px});
  s.r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.start).count();
  return true;
}

bool require_joints(AcquireState& s) {
  if (s.r.model.joints.empty())
    return s.fail(Failure::kNoJoints, "found " + std::to_string(s.r.links.size()) +
                                          " moving regions but no joints between them: bend your "
                                          "elbows and shoulders");
  return true;
}

}  // namespace mn::acquire::stages
