// SPDX-License-Identifier: MIT
// The `poselod` command: argument parsing and dispatch. Errors are one line on stderr; exit
// codes: 0 success, 1 bad input or a failed run, 2 bad usage.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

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

const char* kMainHelp =
    "poselod " POSELOD_VERSION " - pose-aware level of detail for skinned glTF characters\n"
    "\n"
    "usage: poselod <command> [options]\n"
    "\n"
    "commands:\n"
    "  bake IN.glb -o OUT.glb   simplify every mesh of a glTF (skinned ones over sampled poses);\n"
    "                           --lods for a glTF LOD chain, --stream for a progressive .plod\n"
    "  measure REF.glb CAND.glb  pose-aware surface distance between two files, over test poses\n"
    "  preview IN.glb OUT.png   pictures of one or more files in chosen poses\n"
    "  inspect FILE.plod        print a progressive stream's header, levels and chunks; check it\n"
    "  view OUT.glb ...         serve the browser viewer on localhost for a baked file\n"
    "  demo [DIR]               write the procedural demo character to DIR (default out/), bake it\n"
    "                           with the dsd, pose and static methods, measure and picture them\n"
    "\n"
    "  poselod <command> --help   options of a command\n"
    "  poselod --version          version\n"
    "\n"
    "exit codes: 0 success, 1 bad input or failed run, 2 bad usage\n";

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kMainHelp, stderr);
    return kExitUsage;
  }
  const std::string command = argv[1];
  std::vector<std::string> rest(argv + 2, argv + argc);
  ArgReader args(rest);
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(kMainHelp, stdout);
    return 0;
  }
  if (command == "--version") {
    std::printf("poselod %s\n", POSELOD_VERSION);
    return 0;
  }
  if (command == "bake") return bake_main(args);
  if (command == "measure") return measure_main(args);
  if (command == "preview") return preview_main(args);
  if (command == "inspect") return inspect_main(args);
  if (command == "view") return view_main(args);
  if (command == "demo") {
    DemoOptions options;
    for (const std::string& a : rest) {
      if (a == "--help" || a == "-h") {
        std::fputs(kDemoHelp, stdout);
        return 0;
      }
      if (a == "--quiet" || a == "-q") {
        options.quiet = true;
      } else if (a.rfind("-", 0) == 0) {
        return poselod::usage_error("demo", "unknown option '" + a + "'");
      } else {
        options.directory = a;
      }
    }
    return run_demo(options);
  }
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
