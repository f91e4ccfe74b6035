// SPDX-License-Identifier: MIT
#pragma once

// Output files that appear whole or not at all. Every output of the commands is written to a
// flushed temporary file next to its target (".NAME.tmp-XXXXXX", mode 0644) and renamed into
// place, so a failed or interrupted run never leaves a half-written file and never touches a
// previous output. The temporary names are kept in a fixed table for the signal handler
// (remove_temporaries_on_signals); not thread-safe: one thread writes outputs.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace poselod {

// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
bool write_file_atomic(const std::string& path, const std::string& bytes, std::string* error);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporary files of outputs
// being written or staged (by any StagedFiles, write_file_atomic or can_create_next_to), then end
// the process by the same signal. Call once, early in main; previous outputs are untouched either
// way.
void remove_temporaries_on_signals();

// Whether a file can be created next to `path` (its folder exists and takes new files): creates
// the temporary file a write would create and removes it at once. On failure the errno value is
// in `error_number`.
bool can_create_next_to(const std::string& path, int* error_number);

// Several outputs that appear together or not at all: stage() writes each to a flushed
// temporary file next to its target; commit() renames them all into place (in one folder a
// rename does not fail short of a vanished folder; if one does, the ones before it stay). Files
// staged but not committed (an error, or the object destroyed first) are removed, leaving any
// previous outputs untouched.

class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles();
  bool stage(const std::string& path, const std::string& bytes, std::string* error);
  bool stage(const std::string& path, const void* data, size_t size, std::string* error);
  bool commit(std::string* error);

 private:
  std::vector<std::pair<std::string, std::string>> staged_;  // temporary name, target
};

}  // namespace poselod
