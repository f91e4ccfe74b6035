// SPDX-License-Identifier: MIT
// `poselod demo` options (cli/command_line.h).
#include "cli/command_line.h"
#include "demo_command.h"

namespace poselod {

int demo_main(const std::vector<std::string>& args) {
  DemoOptions options;
  std::vector<std::string> directories;
  CommandLine cli("demo", kDemoHelp);
  cli.positionals(&directories);
  cli.flag("-q,--quiet", &options.quiet, "no progress on stderr");
  const int parsed = cli.parse(args);
  if (parsed != 0) return parsed == kHelpShown ? 0 : parsed;
  if (!directories.empty()) options.directory = directories.back();  // the last one given, as before
  return run_demo(options);
}

}  // namespace poselod
