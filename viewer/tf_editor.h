#pragma once
// The live transfer-function editor (Dear ImGui). Intensity data: control points over the data
// histogram (the database metadata's `histogram`, docs/FORMAT.md §7, log-scaled bars) on a
// canvas whose x axis is the sample value and y axis the extinction; drag a point, double-click
// to add one, right-click to remove one, and edit the selected point's value, colour and
// extinction numerically. Label data: a table with colour, opacity and visibility per label
// (every label the function lists or the histogram counts). Save and load in the renderer's
// formats (viewer/transfer_edit.h).
//
// The editor only changes the TransferFunction; the app hands it to the renderer, which
// rebuilds its table for the next frame and reloads no brick.

#include <optional>
#include <string>

#include "render/transfer_function.h"
#include "viewer/transfer_edit.h"

namespace svx::viewer {

class TfEditor {
 public:
  TfEditor(std::optional<Histogram> histogram, int value_bits, std::string default_path);

  // Draws the editor's window; true when `tf` changed (edited or loaded).
  bool draw(render::TransferFunction& tf);

 private:
  bool draw_intensity(render::TransferFunction& tf);
  bool draw_labels(render::TransferFunction& tf);
  bool draw_files(render::TransferFunction& tf);

  std::optional<Histogram> histogram_;
  int value_bits_;
  int selected_ = -1;
  int dragging_ = -1;
  float max_extinction_ = 0.0f;  // canvas y range; 0 = fit to the points on first draw
  char path_[512] = {};
  std::string message_;
};

}  // namespace svx::viewer
