#pragma once
// The construction's enum names (core/split_construction.h), one parser each (core/enum_names.h):
// what svx-build's flags, the build job's TOML keys, svx-accuracy, the Python module and the
// metadata written into the database spell them. The first name of each value is its canonical
// (printed) one; the parsers throw InputError naming `what` and the accepted names.

#include <string_view>

#include "core/split_construction.h"

namespace svx {

TwoMeansSolver parse_solver(std::string_view text, std::string_view what);  // lloyd, exact
std::string_view solver_name(TwoMeansSolver solver);

SplitChoice parse_split_choice(std::string_view text, std::string_view what);  // error, threshold
std::string_view split_choice_name(SplitChoice choice);

InnerResample parse_inner_resample(std::string_view text, std::string_view what);  // mean, dominant
std::string_view inner_resample_name(InnerResample resample);

SplitValues parse_split_values(std::string_view text, std::string_view what);  // median, mean
std::string_view split_values_name(SplitValues values);

}  // namespace svx
