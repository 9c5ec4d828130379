// SPDX-License-Identifier: Apache-2.0
// Fuzz target: model.json parsing (lib/model/model_io.h). Any bytes are refused with a
// reason or give a valid model whose serialisation parses back to the same text, so
// that what the daemon saves it can always load again.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "model/model_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  mn::Model model;
  std::string error;
  if (mn::parse_model_json(text, &model, &error) != mn::Status::kOk) {
    FUZZ_CHECK(!error.empty(), "a refusal without a reason");
    return 0;
  }
  FUZZ_CHECK(mn::validate_model(model).empty(), "an invalid model accepted");
  const std::string once = mn::model_to_json(model);
  mn::Model back;
  FUZZ_CHECK(mn::parse_model_json(once, &back, &error) == mn::Status::kOk, error.c_str());
  FUZZ_CHECK(mn::model_to_json(back) == once, "the round trip changed the model");
  return 0;
}
