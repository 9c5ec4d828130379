// SPDX-License-Identifier: Apache-2.0
// The eval subcommand: loads the files, scores, prints a table or JSON. With
// --supports TRUTH.json (a ground-truth model with textures, as synth writes
// model_gt.json) it also scores the model's link supports against the true ones.
#include "eval/eval_command.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/args.h"
#include "eval/eval.h"
#include "eval/supports.h"
#include "model/model_bundle.h"
#include "model/model_io.h"

namespace mn::tools {

int run_eval(int argc, char** argv) {
  const Args args(argc, argv, {"gt", "model", "poses", "gate", "supports"}, {"json"});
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
  std::vector<SupportScore> supports;
  const auto truth_path = args.value("supports");
  if (truth_path) {
    ModelBundle truth, acquired;
    if (load_model_bundle(*truth_path, &truth, &error) != Status::kOk) throw std::runtime_error(error);
    if (load_model_textures(model_path, model, &acquired.textures, &error) != Status::kOk)
      throw std::runtime_error(error);
    acquired.model = model;
    try {
      supports = score_supports(truth, acquired, gt.links);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(*truth_path + " and " + model_path + ": " + e.what());
    }
  }
  std::string text;
  if (args.flag("json")) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(report_to_json(report));
    if (truth_path) j["supports"] = nlohmann::ordered_json::parse(supports_to_json(supports));
    text = j.dump() + "\n";
  } else {
    text = report_to_table(report) + (truth_path ? supports_to_table(supports) : "");
  }
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace mn::tools
