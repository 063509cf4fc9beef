#pragma once
// Numbers quoted in the analysis's error messages.

#include <string>

namespace plavis::analysis {

/// `value` with 17 significant digits (printf's %.17g), so that the number a message quotes
/// reads back to the value the input held: "2.5", "0.10000000000000001", "nan", "inf".
std::string RoundTripText(double value);

}  // namespace plavis::analysis
