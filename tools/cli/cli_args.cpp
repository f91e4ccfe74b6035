// SPDX-License-Identifier: MIT
#include "cli_args.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "files/staged_files.h"

namespace poselod {

int usage_error(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "poselod: error: %s (see poselod %s--help)\n", message.c_str(),
               command.empty() ? "" : (command + " ").c_str());
  return kExitUsage;
}

bool parse_double(const std::string& s, double* out) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_size(const std::string& s, size_t* out) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (*end != '\0') return false;
  *out = size_t(v);
  return true;
}

namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The path with ".", ".." and the symbolic links of its existing part resolved.
std::string resolved(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  if (ec) return path;
  const fs::path canonical = fs::weakly_canonical(absolute, ec);
  return (ec ? absolute.lexically_normal() : canonical).string();
}

// The folder the atomic writer puts an output's temporary file in ("" for the root) and the file name.
void split_path(const std::string& path, std::string* folder, std::string* name) {
  const size_t slash = path.rfind('/');
  *folder = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
  *name = slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string extension_list(const std::vector<std::string>& extensions) {
  std::string list;
  for (size_t i = 0; i < extensions.size(); ++i)
    list += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + extensions[i];
  return list;
}

}  // namespace

FileIdentity file_identity(const std::string& path) {
  FileIdentity id;
  id.path = resolved(path);
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.device = uint64_t(st.st_dev);
    id.inode = uint64_t(st.st_ino);
  }
  return id;
}

bool same_file(const std::string& a, const std::string& b) {
  const FileIdentity x = file_identity(a), y = file_identity(b);
  return x.path == y.path || (x.exists && y.exists && x.device == y.device && x.inode == y.inode);
}

bool check_output_folder(const std::string& folder, const std::string& name, const std::string& label,
                         std::string* error) {
  const std::string shown = folder.empty() ? std::string("/") : folder;
  struct stat st;
  if (::stat(shown.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT)
      *error = label + ": the folder '" + shown + "' does not exist";
    else if (e == ENOTDIR)
      *error = label + ": the folder '" + shown + "' cannot exist: part of its path is a file";
    else
      *error = label + ": cannot reach the folder '" + shown + "' (" + std::strerror(e) + ")";
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    *error = label + ": '" + shown + "' is not a folder";
    return false;
  }
  // The probe: a temporary file as the output writer creates it, removed at once.
  int e = 0;
  if (!can_create_next_to(folder + "/" + name, &e)) {
    *error = label + ": cannot create files in the folder '" + shown + "' (" + std::strerror(e) + ")";
    return false;
  }
  return true;
}

bool check_outputs(const std::string& command, const std::vector<std::string>& inputs,
                   const std::vector<OutputFile>& outputs, std::string* error) {
  auto label = [](const OutputFile& o) { return o.option.empty() ? o.path : o.option + " " + o.path; };
  for (size_t i = 0; i < outputs.size(); ++i) {
    const OutputFile& o = outputs[i];
    std::string folder, name;
    split_path(o.path, &folder, &name);
    std::error_code ec;
    if (name.empty() || fs::is_directory(o.path, ec)) {
      *error = label(o) + " is a folder; the output needs a file name";
      return false;
    }
    if (!o.extensions.empty()) {
      const std::string n = lower(name);
      bool known = false;
      for (const std::string& e : o.extensions)
        known |= n.size() > e.size() && n.compare(n.size() - e.size(), e.size(), e) == 0;
      if (!known) {
        const size_t dot = name.rfind('.');
        *error = label(o) + ": " + command + " writes " + extension_list(o.extensions) + " files, " +
                 (dot == std::string::npos || dot == 0 ? std::string("and this name has no extension")
                                                       : "not " + name.substr(dot));
        return false;
      }
    }
    for (const std::string& input : inputs)
      if (same_file(o.path, input)) {
        *error = label(o) + " is the same file as the input " + input + "; writing it would overwrite the input";
        return false;
      }
    for (size_t k = 0; k < i; ++k)
      if (same_file(o.path, outputs[k].path)) {
        *error = label(o) + " and " + label(outputs[k]) + " name the same file";
        return false;
      }
    if (!check_output_folder(folder, name, label(o), error)) return false;
  }
  return true;
}

}  // namespace poselod
