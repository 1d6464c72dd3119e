#pragma once
// TIFF stacks (libtiff): a volume whose z-slices are the 2-D images of TIFF files. The spec is
//   * a folder: every *.tif / *.tiff file in it (hidden files skipped), natural order of the names
//     (io/natural_order.h: slice_9 before slice_10);
//   * a glob ("scan/img_*.tif"): the matches, natural order;
//   * a list file (*.txt / *.lst): one slice file per line, in the list's order (blank lines and
//     lines starting with '#' skipped; relative names are relative to the list's folder);
//   * one .tif / .tiff / .btf file: every page (directory) a slice, in file order. Classic TIFF
//     and BigTIFF alike.
// A file with several pages inside a folder, glob or list contributes all its pages in order.
// Each slice: one sample per pixel, 8-bit unsigned (u8), 16-bit unsigned (u16) or signed (i16),
// 32-bit IEEE float (f32); strips or tiles; any compression libtiff decodes (none, LZW and
// Deflate are tested; predictors are undone by libtiff). Values are taken as stored
// (PhotometricInterpretation is not applied). Spacing is 1 1 1 unless the options give one.
//
// Opening checks every slice (size, type, samples per pixel, codec available) before anything is
// read, so a build never starts on a stack it cannot finish: the error names the first slice
// that differs from slice 0. read_box opens only the files of the slices the box spans;
// uncompressed strips are read with pread of just the rows' bytes, other layouts by decoding
// only the strips or tiles the box touches.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// Whether spec names a TIFF stack by its form alone: a .tif/.tiff/.btf file, a glob pattern
// ('*', '?' or '[' in the name) or a .txt/.lst list file. Folders are told apart by
// open_volume(), which looks inside.
bool looks_like_tiff_spec(const std::string& spec);

// Whether path is a folder holding at least one .tif / .tiff file.
bool folder_has_tiff(const std::string& path);

std::unique_ptr<VolumeReader> open_tiff_volume(const std::string& spec,
                                               const VolumeOpenOptions& options = {});

}  // namespace svx
