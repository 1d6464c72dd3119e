#pragma once
// Natural order of file names: runs of digits compare as numbers, so "slice_9.tif" comes before
// "slice_10.tif" and "img2" before "img010". What a user means by the order of numbered slices.

#include <string>
#include <string_view>
#include <vector>

namespace svx {

// True when a sorts before b in natural order (ties between equal numbers written with
// different leading zeros are broken by the plain byte order, so the order is total).
bool natural_less(std::string_view a, std::string_view b);

void natural_sort(std::vector<std::string>& names);

}  // namespace svx
