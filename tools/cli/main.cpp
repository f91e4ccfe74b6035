// SPDX-License-Identifier: MIT
// The `poselod` command: the top-level options (CLI11) and the dispatch to a command, which
// parses the rest of the command line itself (cli/command_line.h). Errors are one line on stderr;
// exit codes: 0 success, 1 bad input or a failed run, 2 bad usage.
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bake/bake_command.h"
#include "cli/cli_args.h"
#include "demo/demo_command.h"
#include "gltf/gltf_io.h"
#include "inspect/inspect_command.h"
#include "measure/measure_command.h"
#include "preview/preview_command.h"
#include "view/view_command.h"

#ifndef POSELOD_VERSION
#define POSELOD_VERSION "0.0.0"
#endif

namespace poselod {
namespace {

struct Command {
  const char* name;
  const char* synopsis;  // the top-level help's line; "\n" continues it in the same column
  int (*run)(const std::vector<std::string>& args);
};

const Command kCommands[] = {
    {"bake", "IN.glb -o OUT.glb   simplify every mesh of a glTF (skinned ones over sampled poses);\n"
             "--lods for a glTF LOD chain, --stream for a progressive .plod",
     bake_main},
    {"measure", "REF.glb CAND.glb  pose-aware surface distance between two files, over test poses", measure_main},
    {"preview", "IN.glb OUT.png   pictures of one or more files in chosen poses", preview_main},
    {"inspect", "FILE.plod        print a progressive stream's header, levels and chunks; check it", inspect_main},
    {"view", "OUT.glb ...         serve the browser viewer on localhost for a baked file", view_main},
    {"demo", "[DIR]               write the procedural demo character to DIR (default out/), bake it\n"
             "with the dsd, pose and static methods, measure and picture them",
     demo_main},
};

std::string main_help() {
  std::string help = "poselod " POSELOD_VERSION " - pose-aware level of detail for skinned glTF characters\n\n"
                     "usage: poselod <command> [options]\n\ncommands:\n";
  for (const Command& c : kCommands) {
    std::string line = std::string("  ") + c.name + " " + c.synopsis;
    for (size_t at = line.find('\n'); at != std::string::npos; at = line.find('\n', at + 1))
      line.insert(at + 1, std::string(27, ' '));
    help += line + "\n";
  }
  return help + "\n"
                "  poselod <command> --help   options of a command\n"
                "  poselod --version          version\n"
                "\n"
                "exit codes: 0 success, 1 bad input or failed run, 2 bad usage\n";
}

int run(int argc, char** argv) {
  const std::string help = main_help();
  CLI::App app(help, "poselod");
  app.set_help_flag();  // --help is read below, so that `poselod help` and `poselod` alone print the same
  bool show_help = false, show_version = false;
  app.add_flag("-h,--help", show_help);
  app.add_flag("--version", show_version);
  app.prefix_command();  // the first other argument is the command; the rest is the command's
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return poselod::usage_error("", e.what());
  }
  std::vector<std::string> rest = app.remaining();
  if (show_help || (!rest.empty() && rest[0] == "help")) {
    std::fputs(help.c_str(), stdout);
    return 0;
  }
  if (show_version) {
    std::printf("poselod %s\n", POSELOD_VERSION);
    return 0;
  }
  if (rest.empty()) {
    std::fputs(help.c_str(), stderr);
    return kExitUsage;
  }
  const std::string command = rest[0];
  rest.erase(rest.begin());
  for (const Command& c : kCommands)
    if (command == c.name) return c.run(rest);
  return poselod::usage_error("", "unknown command '" + command + "'");
}

}  // namespace
}  // namespace poselod

// Exceptions end the run with a one-line error and exit code 1, never an abort: outputs are
// staged, so an unfinished bake leaves nothing behind (StagedFiles removes its temporary files).
int main(int argc, char** argv) {
  poselod::remove_temporaries_on_signals();  // an interrupted bake leaves no temporary files
  try {
    return poselod::run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fputs("poselod: error: out of memory (see --max-memory; --method pose or fewer --poses need less)\n", stderr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "poselod: error: internal error: %s\n", e.what());
  }
  return 1;
}
