// SPDX-License-Identifier: MIT
#include "batch_command.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <new>
#include <set>
#include <utility>

#include "cli/cli_args.h"

namespace poselod {
namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_gltf_name(const fs::path& p) {
  const std::string ext = lower(p.extension().string());
  return ext == ".glb" || ext == ".gltf";
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

bool make_folder(const std::string& dir, const char* what, std::string* error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir, ec)) {
    *error = std::string("cannot create the ") + what + " folder '" + dir + "'" + (ec ? ": " + ec.message() : "");
    return false;
  }
  return true;
}

// One file's bake; exceptions (out of memory above all) become its failure, not the batch's end.
int bake_one(const BakeOptions& options, std::string* failure) {
  try {
    return run_bake(options, failure);
  } catch (const std::bad_alloc&) {
    *failure = options.input + ": out of memory (lower --max-memory to be stopped earlier, or use fewer --poses)";
  } catch (const std::exception& e) {
    *failure = options.input + ": internal error: " + e.what();
  }
  return 1;
}

}  // namespace

bool batch_inputs(const std::string& batch, std::vector<std::string>* inputs, std::string* error) {
  inputs->clear();
  std::error_code ec;
  if (fs::is_directory(batch, ec)) {
    for (fs::directory_iterator it(batch, ec), end; !ec && it != end; it.increment(ec))
      if (is_gltf_name(it->path()) && it->is_regular_file(ec)) inputs->push_back(it->path().string());
    if (ec) {
      *error = "cannot list the folder '" + batch + "': " + ec.message();
      return false;
    }
    std::sort(inputs->begin(), inputs->end());
    return true;
  }
  std::ifstream list(batch);
  if (!list) {
    *error = "cannot open the batch list '" + batch + "'";
    return false;
  }
  const fs::path base = fs::path(batch).parent_path();
  for (std::string line; std::getline(list, line);) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const fs::path p(line);
    inputs->push_back(p.is_absolute() || base.empty() ? p.string() : (base / p).string());
  }
  return true;
}

int run_batch(const BakeOptions& options, const std::string& batch, std::vector<BatchResult>* results) {
  results->clear();
  std::vector<std::string> inputs;
  std::string error;
  auto refuse = [](const std::string& message) {
    std::fprintf(stderr, "poselod: error: %s\n", message.c_str());
    return 1;
  };
  if (!batch_inputs(batch, &inputs, &error)) return refuse(error);
  if (inputs.empty()) return refuse("the batch '" + batch + "' names no .glb or .gltf file");
  if (!make_folder(options.output, "output", &error) || (!options.stream.empty() && !make_folder(options.stream, "stream", &error)) ||
      (!options.report.empty() && !make_folder(options.report, "report", &error)))
    return refuse(error);
  // Before any bake: each folder takes new files, and no output would overwrite an input.
  if (!check_output_folder(options.output, "batch", "-o " + options.output, &error) ||
      (!options.stream.empty() && !check_output_folder(options.stream, "batch", "--stream " + options.stream, &error)) ||
      (!options.report.empty() && !check_output_folder(options.report, "batch", "--report " + options.report, &error)))
    return refuse(error);

  // Each input's bake (or why it is skipped), planned before the first one runs; no output may be
  // an input (same_file, with each input's identity taken once).
  std::set<std::string> input_paths;
  std::set<std::pair<uint64_t, uint64_t>> input_files;
  for (const std::string& input : inputs) {
    const FileIdentity id = file_identity(input);
    input_paths.insert(id.path);
    if (id.exists) input_files.insert({id.device, id.inode});
  }
  auto input_named = [&](const std::string& path) {
    for (const std::string& input : inputs)
      if (same_file(path, input)) return input;
    return path;
  };
  std::vector<BakeOptions> planned(inputs.size());
  std::vector<std::string> skipped(inputs.size());
  std::set<std::string> taken;  // output names already used in this batch
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::string name = fs::path(inputs[i]).stem().string();
    if (!is_gltf_name(inputs[i])) {
      skipped[i] = inputs[i] + ": not a .glb or .gltf file name";
    } else if (!taken.insert(lower(name)).second) {
      skipped[i] = inputs[i] + ": its output name '" + name + ".glb' is taken by an earlier input of the batch";
    } else {
      BakeOptions& o = planned[i];
      o = options;
      o.input = inputs[i];
      o.output = (fs::path(options.output) / (name + ".glb")).string();
      if (!options.stream.empty()) o.stream = (fs::path(options.stream) / (name + ".plod")).string();
      if (!options.report.empty()) o.report = (fs::path(options.report) / (name + ".json")).string();
      for (const std::string* out : {&o.output, &o.stream, &o.report}) {
        if (out->empty()) continue;
        const FileIdentity id = file_identity(*out);
        if (input_paths.count(id.path) || (id.exists && input_files.count({id.device, id.inode})))
          return refuse("batch: the output " + *out + " would overwrite the input " + input_named(*out) +
                        "; choose output folders that hold no input");
      }
    }
  }

  size_t failed = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    BatchResult r;
    r.input = inputs[i];
    if (!options.quiet) std::fprintf(stderr, "poselod: [%zu/%zu] %s\n", i + 1, inputs.size(), inputs[i].c_str());
    if (!skipped[i].empty())
      r.reason = skipped[i];
    else
      r.ok = bake_one(planned[i], &r.reason) == 0;
    if (!r.ok) {
      ++failed;
      if (!options.quiet) std::fprintf(stderr, "poselod: [%zu/%zu] FAILED: %s\n", i + 1, inputs.size(), r.reason.c_str());
    }
    results->push_back(r);
  }
  // The summary is printed even with --quiet: it is the batch's result.
  std::fprintf(stderr, "poselod: batch: %zu of %zu files baked, %zu failed\n", inputs.size() - failed, inputs.size(),
               failed);
  for (const BatchResult& r : *results)
    if (!r.ok) std::fprintf(stderr, "poselod:   failed: %s\n", r.reason.c_str());
  return failed == 0 ? 0 : 1;
}

}  // namespace poselod
