#include "core/split_names.h"

#include "core/enum_names.h"

namespace svx {

namespace {
constexpr EnumName<TwoMeansSolver> kSolverNames[] = {{"lloyd", TwoMeansSolver::kLloyd},
                                                     {"exact", TwoMeansSolver::kExact}};
constexpr EnumName<SplitChoice> kChoiceNames[] = {{"error", SplitChoice::kError},
                                                  {"threshold", SplitChoice::kThreshold}};
constexpr EnumName<InnerResample> kResampleNames[] = {{"mean", InnerResample::kMean},
                                                      {"dominant", InnerResample::kDominant}};
constexpr EnumName<SplitValues> kValuesNames[] = {{"median", SplitValues::kMedian},
                                                  {"mean", SplitValues::kMean}};
}  // namespace

TwoMeansSolver parse_solver(std::string_view text, std::string_view what) {
  return parse_enum(kSolverNames, text, what, "lloyd or exact");
}
std::string_view solver_name(TwoMeansSolver solver) {
  return enum_name(kSolverNames, solver);
}

SplitChoice parse_split_choice(std::string_view text, std::string_view what) {
  return parse_enum(kChoiceNames, text, what, "error or threshold");
}
std::string_view split_choice_name(SplitChoice choice) {
  return enum_name(kChoiceNames, choice);
}

InnerResample parse_inner_resample(std::string_view text, std::string_view what) {
  return parse_enum(kResampleNames, text, what, "mean or dominant");
}
std::string_view inner_resample_name(InnerResample resample) {
  return enum_name(kResampleNames, resample);
}

SplitValues parse_split_values(std::string_view text, std::string_view what) {
  return parse_enum(kValuesNames, text, what, "median or mean");
}
std::string_view split_values_name(SplitValues values) {
  return enum_name(kValuesNames, values);
}

}  // namespace svx
