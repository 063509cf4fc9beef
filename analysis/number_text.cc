#include "analysis/number_text.h"

#include <sstream>

namespace plavis::analysis {

std::string RoundTripText(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

}  // namespace plavis::analysis
