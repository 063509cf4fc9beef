#pragma once
// Pieces of report.html (internal to report.cc and report_tests.cc): number formatting and the
// sections of the statistical tests.

#include <optional>
#include <string>

#include "analysis/plot.h"
#include "core/json.h"
#include "core/text.h"

namespace plavis::analysis::report_html {

using core::Json;

inline std::string Num(const Json& v, int decimals = 3) {
  if (v.is_null()) return "<span class=\"null\">–</span>";
  if (!v.is_number()) return plot::Escape(v.get<std::string>());
  return core::Format("%.*f", decimals, v.get<double>());
}

/// A p-value as a paper prints it: 3 decimals, "< 0.001" below.
inline std::string PValue(const Json& v) {
  if (v.is_null()) return Num(v);
  const double p = v.get<double>();
  return p < 0.001 ? "&lt; 0.001" : core::Format("%.3f", p);
}

inline std::string Percent(const Json& v, int decimals = 1) {
  return v.is_null() ? Num(v) : core::Format("%.*f", decimals, 100 * v.get<double>());
}

inline std::string IntervalText(const Json& v, double scale, int decimals) {
  if (v.is_null()) return "";
  return core::Format(" <span class=\"ci\">[%.*f, %.*f]</span>", decimals,
                      scale * v[0].get<double>(), decimals, scale * v[1].get<double>());
}

inline std::optional<double> Opt(const Json& v) {
  return v.is_null() ? std::nullopt : std::optional<double>(v.get<double>());
}

/// An SNR as the page prints it ("−24 dB" style numbers with a sign: "-24", "+0").
inline std::string SnrText(const Json& v) {
  return v.is_null() ? std::string("–") : core::Format("%+g", v.get<double>());
}

/// The repeated-measures ANOVA and its paired t-tests.
std::string AnovaSection(const Json& summary);
/// McNemar's tests between conditions (pooled and per SNR).
std::string McNemarSection(const Json& summary);
/// The McGurk table (tables 5.5-5.7) and its McNemar tests.
std::string McGurkSection(const Json& summary);

}  // namespace plavis::analysis::report_html
