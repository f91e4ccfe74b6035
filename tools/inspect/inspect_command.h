// SPDX-License-Identifier: MIT
#pragma once

// `poselod inspect FILE.plod`: prints a stream's header, skins, meshes with their level error
// tables, and the chunk list with every checksum checked, then decodes the whole stream the way
// an engine would (PlodDecoder, in 64 KiB pieces) so every count, index and split is validated.
// Exit code 0 when the stream is complete and valid, 1 otherwise (the problem named on stderr),
// 2 for bad usage.

#include <string>
#include <vector>

namespace poselod {

// The command line after "inspect"; the exit code.
int inspect_main(const std::vector<std::string>& args);

}  // namespace poselod
