// SPDX-License-Identifier: MIT
#include "command_line.h"

#include <algorithm>
#include <cstdio>

#include "help_formatter.h"

namespace poselod {

CommandLine::CommandLine(std::string command, const std::string& description, const std::string& footer)
    : command_(std::move(command)), app_(std::make_shared<CLI::App>(description, command_)) {
  app_->footer(footer);
  app_->set_help_flag("-h,--help", "this help");
  // Like the hand-written parsers before: a repeated option's last value wins.
  app_->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

void CommandLine::group(const std::string& title) { group_ = title.empty() ? std::string("Options") : title; }

CLI::Option* CommandLine::declared(CLI::Option* option, const std::string& value_name, const Rule& rule) {
  option->group(group_)->type_name(value_name)->transform(rule.check);
  missing_[option] = rule.missing;
  return option;
}

CLI::Option* CommandLine::value(const std::string& names, std::function<void(const std::string&)> store,
                                const std::string& value_name, const std::string& help, const Rule& rule) {
  return declared(app_->add_option_function<std::string>(names, std::move(store), help), value_name, rule);
}

CLI::Option* CommandLine::each(const std::string& names, std::vector<std::string>* target,
                               const std::string& value_name, const std::string& help, const Rule& rule) {
  // One value per occurrence (not the arguments after it), all occurrences kept in order.
  return declared(app_->add_option(names, *target, help)
                      ->expected(1)
                      ->allow_extra_args(false)
                      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll),
                  value_name, rule);
}

CLI::Option* CommandLine::flag(const std::string& names, bool* target, const std::string& help) {
  return app_->add_flag(names, *target, help)->group(group_);
}

CLI::Option* CommandLine::flag(const std::string& names, std::function<void()> set, const std::string& help) {
  return app_->add_flag_callback(names, std::move(set), help)->group(group_);
}

CLI::Option* CommandLine::positionals(std::vector<std::string>* target) {
  return app_->add_option("inputs", *target)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->group("");
}

void CommandLine::alias(const std::string& spelling, const std::string& name) { aliases_[spelling] = name; }

int CommandLine::parse(const std::vector<std::string>& args) {
  std::map<std::string, std::string> shown_as;
  for (const auto& [spelling, name] : aliases_) shown_as[name] = spelling;
  app_->formatter(std::make_shared<HelpFormatter>(shown_as));
  std::vector<std::string> reversed;  // CLI11 takes the arguments last first
  for (auto it = args.rbegin(); it != args.rend(); ++it) {
    const auto alias = aliases_.find(*it);
    reversed.push_back(alias == aliases_.end() ? *it : alias->second);
  }
  // --help wins over any mistake in the other arguments.
  for (const std::string& arg : args) {
    if (arg == "--") break;
    if (arg == "-h" || arg == "--help") {
      std::fputs(app_->help().c_str(), stdout);
      return kHelpShown;
    }
  }
  try {
    app_->parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_->help().c_str(), stdout);
    return kHelpShown;
  } catch (const CLI::ParseError& e) {
    return usage_error(message(e, args));
  }
  return 0;
}

std::string CommandLine::message(const CLI::ParseError& error, const std::vector<std::string>& args) const {
  if (dynamic_cast<const CLI::ExtrasError*>(&error)) {
    for (const std::string& arg : app_->remaining())
      if (arg.size() > 1 && arg[0] == '-') return "unknown option '" + arg + "'";
    return error.what();
  }
  // CLI11 starts the message with the option's name and a colon.
  const std::string what = error.what();
  for (const CLI::Option* option : app_->get_options()) {
    const std::string name = option->get_name();
    if (what.compare(0, name.size() + 1, name + ":") != 0) continue;
    const bool missing = dynamic_cast<const CLI::ArgumentMismatch*>(&error) != nullptr;
    const auto m = missing_.find(option);
    std::string rest = what.substr(name.size() + 1);
    if (!rest.empty() && rest[0] == ' ') rest.erase(0, 1);
    if (missing && m != missing_.end()) rest = m->second;
    return spelling(*option, args) + " " + rest;
  }
  return what;
}

std::string CommandLine::spelling(const CLI::Option& option, const std::vector<std::string>& args) const {
  const std::vector<std::string> names = CLI::detail::split(option.get_name(false, true), ',');
  auto is_name = [&](const std::string& s) { return std::find(names.begin(), names.end(), s) != names.end(); };
  std::string spelled = option.get_name();
  for (const std::string& arg : args) {
    const auto alias = aliases_.find(arg);
    if (alias != aliases_.end()) {
      if (is_name(alias->second)) spelled = arg;
    } else if (arg.compare(0, 2, "--") == 0) {
      if (is_name(arg.substr(0, arg.find('=')))) spelled = arg.substr(0, arg.find('='));
    } else if (arg.size() > 1 && arg[0] == '-' && is_name(arg.substr(0, 2))) {
      spelled = arg.substr(0, 2);
    }
  }
  return spelled;
}

}  // namespace poselod
