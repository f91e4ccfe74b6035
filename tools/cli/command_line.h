// SPDX-License-Identifier: MIT
#pragma once

// One command's command line (CLI11). Each option is declared once, with its names, where its
// value goes, its help and its rule (value_rules.h); that declaration is the parser, the --help
// text (help_formatter.h) and the usage error. Accepted: "--name value", "--name=value",
// "-x value", "-xvalue", flags, positional arguments anywhere, "--" before positionals that
// start with '-'. A repeated option's last value wins, except for the repeatable ones (each()).
//
// parse() returns 0 when the command should run, kHelpShown after printing --help (the command
// exits 0), or kExitUsage after printing one usage error (cli_args.h usage_error):
//   "poselod: error: MESSAGE (see poselod COMMAND --help)"
// where MESSAGE is the option as it was spelled followed by its rule's message (a value that
// breaks the rule, or `Rule::missing` when no value follows the option), or
// "unknown option 'NAME'". What involves several options or the positionals is the command's
// to check after parse(), with usage_error().

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_args.h"
#include "value_rules.h"

namespace poselod {

constexpr int kHelpShown = -1;

class CommandLine {
 public:
  // `description`: the usage lines and notes above the options; `footer`: notes below them.
  CommandLine(std::string command, const std::string& description, const std::string& footer = "");
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  CLI::App& app() { return *app_; }
  const std::string& command() const { return command_; }

  // The options declared from now on are listed under `title` ("" for no title).
  void group(const std::string& title);

  // An option with a value, converted into *target once `rule` accepts it. The help shows
  // the default captured from *target (override it with ->default_str()).
  template <class T>
  CLI::Option* value(const std::string& names, T* target, const std::string& value_name, const std::string& help,
                     const Rule& rule) {
    return declared(app_->add_option(names, *target, help)->capture_default_str(), value_name, rule);
  }
  // An option whose accepted value goes to `store` (lists, or values that set several fields).
  CLI::Option* value(const std::string& names, std::function<void(const std::string&)> store,
                     const std::string& value_name, const std::string& help, const Rule& rule);
  // An option that may be given many times, each value appended to *target.
  CLI::Option* each(const std::string& names, std::vector<std::string>* target, const std::string& value_name,
                    const std::string& help, const Rule& rule);
  CLI::Option* flag(const std::string& names, bool* target, const std::string& help);
  CLI::Option* flag(const std::string& names, std::function<void()> set, const std::string& help);
  // The positional arguments, in order (not listed in the help: the usage lines name them).
  CLI::Option* positionals(std::vector<std::string>* target);
  // A name CLI11 cannot declare, such as gltfpack's "-si": the argument `spelling` is read as the
  // declared long name `name`, and the help shows `spelling`.
  void alias(const std::string& spelling, const std::string& name);

  int parse(const std::vector<std::string>& args);
  // The usage error of this command (kExitUsage).
  int usage_error(const std::string& message) const { return poselod::usage_error(command_, message); }

 private:
  CLI::Option* declared(CLI::Option* option, const std::string& value_name, const Rule& rule);
  std::string message(const CLI::ParseError& error, const std::vector<std::string>& args) const;
  std::string spelling(const CLI::Option& option, const std::vector<std::string>& args) const;

  std::string command_;
  std::shared_ptr<CLI::App> app_;
  std::string group_ = "Options";
  std::map<const CLI::Option*, std::string> missing_;
  std::map<std::string, std::string> aliases_;  // spelling -> declared name
};

}  // namespace poselod
