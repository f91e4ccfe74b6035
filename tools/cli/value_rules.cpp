// SPDX-License-Identifier: MIT
#include "value_rules.h"

#include <cstdio>

#include "cli_args.h"

namespace poselod {

Rule custom(std::function<bool(std::string&)> accept, const std::string& message) {
  CLI::Validator check(
      [accept = std::move(accept), message](std::string& value) { return accept(value) ? std::string() : message; }, "");
  return {check, message};
}

Rule number(std::function<bool(double)> ok, const std::string& message) {
  return custom(
      [ok = std::move(ok)](std::string& value) {
        double v = 0;
        if (!parse_double(value, &v) || !ok(v)) return false;
        char exact[64];  // hexadecimal: CLI11's strtold reads back exactly this double
        std::snprintf(exact, sizeof(exact), "%a", v);
        value = exact;
        return true;
      },
      message);
}

Rule integer(size_t lo, size_t hi, const std::string& message) {
  return custom(
      [lo, hi](std::string& value) {
        size_t v = 0;
        if (!parse_size(value, &v) || v < lo || v > hi) return false;
        value = std::to_string(v);  // no leading zero: CLI11 reads it in base 10
        return true;
      },
      message);
}

Rule choice(const std::vector<std::pair<std::string, std::string>>& names_values, const std::string& missing,
            const std::string& wrong, bool quote) {
  CLI::Validator check(
      [names_values, wrong, quote](std::string& value) {
        for (const auto& [name, converted] : names_values)
          if (value == name) {
            value = converted;
            return std::string();
          }
        return quote ? wrong + ", not '" + value + "'" : wrong;
      },
      "");
  return {check, missing};
}

Rule text(const std::string& message, bool allow_empty) {
  return custom([allow_empty](std::string& value) { return allow_empty || !value.empty(); }, message);
}

}  // namespace poselod
