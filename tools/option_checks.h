// Option checks with plain messages ("--traversal-cost: must be a positive number, got 0") in
// place of CLI11's ranges ("Value 0 not in range 0.000000 to 1.79e308"). They read the text as
// given, so "nan" and "inf" are named as such, and they refuse what CLI11's ranges let through
// (NaN compares false to both bounds).
#pragma once

#include <CLI/CLI.hpp>

#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace kdt::tools {

inline std::string plain_number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// A finite number above LO (or from LO, when LO_INCLUDED) up to HI; WANTED says so in words.
inline CLI::Validator number_check(double lo, bool lo_included, double hi, const std::string& wanted) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(text.c_str(), &end);
        const bool number = !text.empty() && *end == '\0' && errno != ERANGE && std::isfinite(x);
        if (number && (x > lo || (lo_included && x == lo)) && x <= hi) return {};
        return "must be " + wanted + ", got " + text;
      },
      wanted);
}

// Finite and > 0.
inline CLI::Validator positive_number() { return number_check(0, false, HUGE_VAL, "a positive number"); }

// Finite, in [LO, HI].
inline CLI::Validator number_between(double lo, double hi) {
  return number_check(lo, true, hi, "a number from " + plain_number(lo) + " to " + plain_number(hi));
}

// A whole number in [LO, HI] (HI = INT_MAX, for an int option: "LO or more").
inline CLI::Validator whole_number(long long lo, long long hi = INT_MAX) {
  const std::string wanted = "a whole number" + (hi == INT_MAX ? ", " + std::to_string(lo) + " or more"
                                                               : " from " + std::to_string(lo) + " to " + std::to_string(hi));
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long x = std::strtoll(text.c_str(), &end, 10);
        if (!text.empty() && *end == '\0' && errno != ERANGE && x >= lo && x <= hi) return {};
        return "must be " + wanted + ", got " + text;
      },
      wanted);
}

// A size in bytes: a number with an optional unit K, M, G or T (powers of 1024; "KiB", "KB" and
// "K" alike, any case), as "6G", "1.5 GiB" or "800000000". The text becomes the whole number of
// bytes, for a uint64_t option.
inline CLI::Validator byte_size() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string wanted = "a size such as 6G or 512M (K, M, G, T: powers of 1024), got " + text;
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || errno == ERANGE || !std::isfinite(x) || x < 0) return "must be " + wanted;
        std::string unit(end);
        unit.erase(0, unit.find_first_not_of(' '));
        for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
        double scale = 1;
        const std::string prefixes = "KMGT";
        if (!unit.empty() && unit != "B") {
          const size_t p = prefixes.find(unit[0]);
          const std::string rest = unit.substr(1);
          if (p == std::string::npos || !(rest.empty() || rest == "B" || rest == "IB")) return "must be " + wanted;
          scale = std::ldexp(1.0, 10 * int(p + 1));
        }
        const double bytes = std::floor(x * scale);
        // Less than a byte would read as 0, "no limit": refused rather than taken so.
        if (bytes >= 18446744073709551615.0 || (x > 0 && bytes < 1)) return "must be " + wanted;
        text = std::to_string(static_cast<unsigned long long>(bytes));
        return {};
      },
      "SIZE");
}

}  // namespace kdt::tools
