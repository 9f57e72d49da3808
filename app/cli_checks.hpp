// Checks of command-line values shared by the subcommands, with messages that name the value
// and what is allowed (CLI11 prefixes the option's name).
#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace vdwgran {

// A whole number >= 1, parsed as a signed integer first so that "-1" does not wrap to 2^64 - 1.
inline CLI::Validator at_least_one() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::size_t used = 0;
        long long value = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (text.empty() || used != text.size() || value < 1) {
          return "'" + text + "' is not allowed (an integer >= 1)";
        }
        return std::string();
      },
      "INT>=1");
}

}  // namespace vdwgran
