// The pieces of Prometheus' text exposition format 0.0.4
// (prometheus.io/docs/instrumenting/exposition_formats): how a value, a
// label value and a HELP text are written.
#pragma once

#include <string>
#include <string_view>

namespace pmf::metrics {

// The Content-Type a scrape of this format gets.
inline constexpr char kTextFormatContentType[] = "text/plain; version=0.0.4; charset=utf-8";

// Shortest text that parses back to `value` ("3", "0.005", "1e-05"), and
// "+Inf", "-Inf", "NaN" as the format spells them.
std::string FormatValue(double value);

// A label value between its double quotes: backslash, double quote and line
// feed escaped as \\, \" and \n.
std::string EscapeLabelValue(std::string_view value);

// A HELP text: backslash and line feed escaped as \\ and \n (a double quote
// stays as it is there).
std::string EscapeHelp(std::string_view help);

// [a-zA-Z_:][a-zA-Z0-9_:]* for metric names; label names also exclude ':'.
bool IsValidMetricName(std::string_view name);
bool IsValidLabelName(std::string_view name);

}  // namespace pmf::metrics
