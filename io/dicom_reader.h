#pragma once
// DICOM series (GDCM): a folder holding the slices of one series, or "FOLDER:SERIES_UID" to
// pick one series from a folder holding several (the error for a folder of several series
// lists their UIDs, slice counts and descriptions). Files that are not DICOM images are
// skipped, as is DICOMDIR.
//
// Slices are ordered by ImagePositionPatient projected on the slice normal (the cross product
// of ImageOrientationPatient's row and column directions), whatever the file names or
// InstanceNumbers say, so series written in any order or with decreasing positions read the
// same. Voxel (x, y, z) is column x, row y of the z-th slice along the normal.
// Spacing: x = PixelSpacing[1] (between columns), y = PixelSpacing[0] (between rows), z = the
// distance between consecutive slice positions, which must be even (every gap within 1% of
// their mean, else an InputError naming the first gap that differs); two slices at one
// position, differing orientations, sizes or pixel formats are errors too.
//
// Values: every slice's stored values v (8/16-bit, signed or not, any transfer syntax GDCM
// decodes) are mapped to RescaleSlope · v + RescaleIntercept (slope 1, intercept 0 when
// absent; per slice), rounded to the nearest integer and clamped to [-32768, 32767]: the volume
// is int16 (i16) in Hounsfield units for CT. A box decodes only the slices it spans (each
// whole: DICOM frames are not tiled).

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// "FOLDER" or "FOLDER:UID" where FOLDER is a directory: the folder and the UID ("" if none).
std::pair<std::string, std::string> split_dicom_spec(const std::string& spec);

std::unique_ptr<VolumeReader> open_dicom_volume(const std::string& spec);

}  // namespace svx
