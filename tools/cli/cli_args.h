// SPDX-License-Identifier: MIT
#pragma once

// What the commands share around their command lines (parsed by CLI11: command_line.h): strict
// number parsing, the usage-error exit code and message, and the checks of the files a command
// will write, made before it does any work.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace poselod {

constexpr int kExitUsage = 2;

// Prints "poselod: error: MESSAGE (see poselod COMMAND --help)" and returns kExitUsage.
int usage_error(const std::string& command, const std::string& message);

bool parse_double(const std::string& s, double* out);  // finite numbers only
bool parse_size(const std::string& s, size_t* out);    // non-negative integers only

// A file a command will write.
struct OutputFile {
  std::string path;
  std::string option;                   // what named it on the command line ("-o"; "" for a positional)
  std::vector<std::string> extensions;  // accepted name endings, lower case (".glb"), any case matches; empty: any
};

// The checks made before a command loads or computes anything, so that a mistake in naming its
// outputs costs nothing and leaves every file as it was. False, with a one-line message naming
// the file and the problem in `error`, when an output
//  - does not end in one of its extensions (the message lists the ones the command writes);
//  - is one of the `inputs`, or the same file as another output: the same path once ".", ".."
//    and symbolic links are resolved, or, for files that exist, the same device and inode (a hard
//    link);
//  - is an existing folder;
//  - goes into a folder that fails check_output_folder.
// `command` names the command in the messages ("bake").
bool check_outputs(const std::string& command, const std::vector<std::string>& inputs,
                   const std::vector<OutputFile>& outputs, std::string* error);

// Whether the outputs can be written into `folder` (the folder part of an output's path, "" for
// the root): it must exist and be a folder in which a file can be created, probed by creating and
// removing an empty temporary file named as the output writer (files/staged_files.h) names its own
// ("FOLDER/.NAME.tmp-XXXXXX", with `name` the output's file name). `label` starts the message.
bool check_output_folder(const std::string& folder, const std::string& name, const std::string& label,
                         std::string* error);

// The same file: the same path once resolved, or, for two existing files, the same inode.
bool same_file(const std::string& a, const std::string& b);
// What same_file compares, for checking many names against many: the path with ".", ".." and the
// symbolic links of its existing part resolved, and, for an existing file, its device and inode.
struct FileIdentity {
  std::string path;
  bool exists = false;
  uint64_t device = 0, inode = 0;
};
FileIdentity file_identity(const std::string& path);

}  // namespace poselod
