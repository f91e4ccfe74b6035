// SPDX-License-Identifier: MIT
#pragma once

// The --help of a command, written by CLI11 from the command's option declarations
// (command_line.h) in poselod's compact layout:
//
//   DESCRIPTION (the usage lines and notes, as given)
//
//   GROUP TITLE (none for CLI11's default group "Options")
//     -o, --output OUT.glb   help text, wrapped at 100 columns               [default]
//
//   FOOTER
//
// Every option of the app is listed except the help flag itself, hidden options and positional
// arguments (the usage lines name those). A name CLI11 cannot spell is shown as the user types
// it (`shown_as`: "--si" as "-si"). The default is the option's default string, when it has one.

#include <map>
#include <string>

#include <CLI/CLI.hpp>

namespace poselod {

class HelpFormatter : public CLI::Formatter {
 public:
  explicit HelpFormatter(std::map<std::string, std::string> shown_as = {}) : shown_as_(std::move(shown_as)) {}
  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override;

  // One option's entry: its names and value, then its help and default, wrapped.
  std::string entry(const CLI::Option& option) const;

 private:
  std::map<std::string, std::string> shown_as_;
};

}  // namespace poselod
