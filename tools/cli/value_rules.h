// SPDX-License-Identifier: MIT
#pragma once

// The rules an option's value must follow, as CLI11 transforms (CLI::Option::transform). A rule
// accepts a value, rewriting it to the form CLI11 converts to the option's variable without loss
// (a number exactly as parse_double / parse_size read it, a choice as its enum's number), or
// refuses it with what is wrong: the rest of a sentence that starts with the option as the user
// spelled it ("needs a number in (0, 1]"); command_line.h prints it as the usage error.
// `missing` is that sentence's rest when no value follows the option at all.

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace poselod {

struct Rule {
  CLI::Validator check;
  std::string missing;
};

// A finite number (parse_double) for which `ok` holds; `message` both when it does not and when missing.
Rule number(std::function<bool(double)> ok, const std::string& message);

// A non-negative integer (parse_size) in [lo, hi].
Rule integer(size_t lo, size_t hi, const std::string& message);

// One of `names`, converted to `values[i]` (an enum's number, or the name itself). `missing` when
// there is no value; `wrong` when it is none of them, followed by ", not 'VALUE'" if `quote`.
Rule choice(const std::vector<std::pair<std::string, std::string>>& names_values, const std::string& missing,
            const std::string& wrong, bool quote);
template <class Enum>
Rule choice(const std::vector<std::pair<std::string, Enum>>& names, const std::string& missing, const std::string& wrong,
            bool quote) {
  std::vector<std::pair<std::string, std::string>> values;
  for (const auto& [name, value] : names) values.emplace_back(name, std::to_string(static_cast<long long>(value)));
  return choice(values, missing, wrong, quote);
}

// Any text; an empty one too unless `allow_empty` is false (then `message` for it).
Rule text(const std::string& message, bool allow_empty = true);

// A value `accept` reads (and may rewrite to what the option converts); `message` when it refuses.
Rule custom(std::function<bool(std::string&)> accept, const std::string& message);

}  // namespace poselod
