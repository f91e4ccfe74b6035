// SPDX-License-Identifier: MIT
#include "help_formatter.h"

#include <sstream>
#include <vector>

namespace poselod {
namespace {

constexpr size_t kHelpColumn = 25;  // where the help text starts
constexpr size_t kWidth = 100;

// `text` broken into lines of at most `width` characters at spaces (and at its own newlines).
std::vector<std::string> wrap(const std::string& text, size_t width) {
  std::vector<std::string> lines;
  std::istringstream paragraphs(text);
  std::string paragraph;
  while (std::getline(paragraphs, paragraph)) {
    std::istringstream words(paragraph);
    std::string word, line;
    while (words >> word) {
      if (!line.empty() && line.size() + 1 + word.size() > width) {
        lines.push_back(line);
        line.clear();
      }
      line += (line.empty() ? "" : " ") + word;
    }
    lines.push_back(line);
  }
  return lines;
}

}  // namespace

std::string HelpFormatter::entry(const CLI::Option& option) const {
  std::string names;
  for (const std::string& name : CLI::detail::split(option.get_name(false, true), ',')) {
    const auto shown = shown_as_.find(name);
    names += (names.empty() ? "" : ", ") + (shown == shown_as_.end() ? name : shown->second);
  }
  std::string left = "  " + names;
  if (option.get_type_size_max() > 0 && !option.get_type_name().empty()) left += " " + option.get_type_name();
  std::string help = option.get_description();
  if (option.get_type_size_max() > 0 && !option.get_default_str().empty())
    help += "  [" + option.get_default_str() + "]";
  std::string out = left;
  const std::string indent(kHelpColumn, ' ');
  bool first = true;
  for (const std::string& line : wrap(help, kWidth - kHelpColumn)) {
    if (first && left.size() + 1 <= kHelpColumn)
      out += std::string(kHelpColumn - left.size(), ' ') + line;
    else
      out += "\n" + indent + line;
    first = false;
  }
  return out + "\n";
}

std::string HelpFormatter::make_help(const CLI::App* app, std::string, CLI::AppFormatMode) const {
  std::string out = app->get_description();
  if (!out.empty() && out.back() != '\n') out += "\n";
  bool listed = false;
  for (const std::string& group : app->get_groups()) {
    const std::vector<const CLI::Option*> options = app->get_options([&](const CLI::Option* o) {
      return o->get_group() == group && o->nonpositional() && o != app->get_help_ptr();
    });
    if (group.empty() || options.empty()) continue;
    if (!listed) out += "\n";
    listed = true;
    if (group != "Options") out += group + "\n";
    for (const CLI::Option* o : options) out += entry(*o);
  }
  const std::string footer = app->get_footer();
  if (!footer.empty()) out += "\n" + footer + (footer.back() == '\n' ? "" : "\n");
  return out;
}

}  // namespace poselod
