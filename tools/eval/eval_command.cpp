// SPDX-License-Identifier: Apache-2.0
// The eval subcommand: loads the three files, scores, prints a table or JSON.
#include "eval/eval_command.h"

#include <cstdio>
#include <stdexcept>

#include "common/args.h"
#include "eval/eval.h"
#include "model/model_io.h"

namespace mn::tools {

int run_eval(int argc, char** argv) {
  const Args args(argc, argv, {"gt", "model", "poses", "gate"}, {"json"});
  args.expect_positional(0, "");
  const std::string gt_path = args.required("gt");
  const std::string model_path = args.required("model");
  const double gate = args.real("gate", 30.0, 0.0, 1e6);

  std::string error;
  GroundTruth gt;
  if (load_ground_truth(gt_path, &gt, &error) != Status::kOk) throw std::runtime_error(error);
  Model model;
  if (load_model(model_path, &model, &error) != Status::kOk) throw std::runtime_error(error);
  std::vector<PoseRecord> poses;
  const auto poses_path = args.value("poses");
  if (poses_path && load_pose_log(*poses_path, &poses, &error) != Status::kOk) throw std::runtime_error(error);

  EvalReport report;
  try {
    report = evaluate(gt, model, poses_path ? &poses : nullptr, gate);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(model_path + ": " + e.what());
  }
  const std::string text = args.flag("json") ? report_to_json(report) + "\n" : report_to_table(report);
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace mn::tools
