#include <iostream>
#include <string>
#include <vector>

#include "app/cli/cli_app.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv, argv + argc);
  return saccade::cli::RunCli(args, std::cout, std::cerr);
}
