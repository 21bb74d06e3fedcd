// libFuzzer target for the task-file parser: any input either parses or throws io::InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "contactplan/io/error.h"
#include "contactplan/model/task.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    contactplan::model::ParseTaskText(text, "fuzz.yaml", {"seed=3", "sim.h=0.05"});
  } catch (const contactplan::io::InputError&) {
  }
  return 0;
}
