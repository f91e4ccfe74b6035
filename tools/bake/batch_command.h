// SPDX-License-Identifier: MIT
#pragma once

// `poselod bake --batch LIST.txt|DIR -o OUTDIR [bake options]`: bakes many files with one set of
// options, for unattended runs over an asset library.
//
// Inputs: every line of LIST.txt that is not empty or a '#' comment names a glTF file (relative
// names are relative to the list's folder); or every *.glb / *.gltf directly in DIR, sorted by
// name. Outputs: OUTDIR/NAME.glb for input NAME.glb or NAME.gltf (OUTDIR is created); with
// --stream DIR2 or --report DIR3 also DIR2/NAME.plod and DIR3/NAME.json. Each file is baked as
// `poselod bake` would bake it alone (all its outputs appear together or not at all); a file that
// fails - bad input, out of memory, an output name another input already took - is reported and
// the batch goes on. A summary lists the files baked and every failure with its reason. Refused
// before the first bake, with one line: an output folder that cannot be created or takes no new
// file, and an output that would be one of the inputs (-o naming the inputs' folder).
//
// Exit code: 0 when every file was baked, 1 when any failed or the batch named no file.

#include <string>
#include <vector>

#include "bake_command.h"

namespace poselod {

struct BatchResult {
  std::string input;
  bool ok = false;
  std::string reason;  // why it failed
};

// Reads the input list (a list file or a folder); false with `error` if it cannot be read.
bool batch_inputs(const std::string& batch, std::vector<std::string>* inputs, std::string* error);

// Bakes every input with `options` (its input, output, stream and report are set per file; output,
// stream and report name folders). Returns the exit code and fills `results` (one per input, in order).
int run_batch(const BakeOptions& options, const std::string& batch, std::vector<BatchResult>* results);

}  // namespace poselod
