#include "tests/support/run_process.h"

#include "engine/core/process.h"

namespace saccade::test {

ProcessResult RunProcess(const std::vector<std::string>& argv) {
  ProcessResult r;
  auto c = RunCapture(argv);
  if (!c.ok()) {
    r.err = c.status().message();
    return r;
  }
  r.exit_code = c->exit_code;
  r.out = std::move(c->out);
  r.err = std::move(c->err);
  return r;
}

}  // namespace saccade::test
