#include "viewer/tf_editor.h"

#include <fmt/format.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

namespace svx::viewer {
namespace {

ImU32 rgb_u32(const Color& c, float alpha = 1.0f) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(c[0], c[1], c[2], alpha));
}

}  // namespace

TfEditor::TfEditor(std::optional<Histogram> histogram, int value_bits, std::string default_path)
    : histogram_(std::move(histogram)), value_bits_(value_bits) {
  std::strncpy(path_, default_path.c_str(), sizeof path_ - 1);
}

bool TfEditor::draw(render::TransferFunction& tf) {
  bool changed = false;
  ImGui::SetNextWindowPos(ImVec2(10, 325), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(430, 270), ImGuiCond_FirstUseEver);
  if (ImGui::Begin("Transfer function")) {
    changed = tf.kind == ValueKind::kLabel ? draw_labels(tf) : draw_intensity(tf);
    ImGui::Separator();
    changed = draw_files(tf) || changed;
  }
  ImGui::End();
  return changed;
}

bool TfEditor::draw_intensity(render::TransferFunction& tf) {
  bool changed = false;
  auto& pts = tf.points;
  const double vmax = double((1u << value_bits_) - 1u);
  if (max_extinction_ <= 0.0f) {
    float m = 0.0f;
    for (const auto& p : pts) m = std::max(m, p.extinction);
    max_extinction_ = m > 0.0f ? 1.25f * m : 1.0f;
  }
  ImGui::SliderFloat("extinction axis", &max_extinction_, 1e-3f, 1e3f, "%.3g",
                     ImGuiSliderFlags_Logarithmic);

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 size(std::max(ImGui::GetContentRegionAvail().x, 100.0f), 110.0f);
  ImGui::InvisibleButton("canvas", size,
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(origin, ImVec2(origin.x + size.x, origin.y + size.y),
                    IM_COL32(30, 30, 36, 255));
  auto x_of = [&](double v) { return origin.x + float(v / vmax) * size.x; };
  auto y_of = [&](float e) {
    return origin.y + size.y * (1.0f - std::clamp(e / max_extinction_, 0.0f, 1.0f));
  };
  auto value_at = [&](float x) {
    return std::clamp(double((x - origin.x) / size.x) * vmax, 0.0, vmax);
  };
  auto ext_at = [&](float y) {
    return std::clamp((1.0f - (y - origin.y) / size.y) * max_extinction_, 0.0f, max_extinction_);
  };

  // The histogram, log-scaled: what values the volume holds, so points go where the data is.
  if (histogram_ && !histogram_->counts.empty()) {
    double top = 0.0;
    for (uint64_t c : histogram_->counts) top = std::max(top, std::log1p(double(c)));
    if (top > 0.0)
      for (std::size_t i = 0; i < histogram_->counts.size(); ++i) {
        const double lo = double(i) * histogram_->bin_width, hi = lo + histogram_->bin_width;
        const float h = float(std::log1p(double(histogram_->counts[i])) / top) * size.y;
        dl->AddRectFilled(ImVec2(x_of(lo), origin.y + size.y - h),
                          ImVec2(std::max(x_of(hi), x_of(lo) + 1.0f), origin.y + size.y),
                          IM_COL32(90, 90, 110, 255));
      }
  }
  // The piecewise-linear extinction, held flat beyond the end points (as the table is).
  if (!pts.empty()) {
    ImVec2 prev(origin.x, y_of(pts.front().extinction));
    for (const auto& p : pts) {
      const ImVec2 q(x_of(p.value), y_of(p.extinction));
      dl->AddLine(prev, q, IM_COL32(230, 230, 230, 255), 1.5f);
      prev = q;
    }
    dl->AddLine(prev, ImVec2(origin.x + size.x, prev.y), IM_COL32(230, 230, 230, 255), 1.5f);
  }
  const ImVec2 mouse = ImGui::GetIO().MousePos;
  int under = -1;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const float dx = mouse.x - x_of(pts[i].value), dy = mouse.y - y_of(pts[i].extinction);
    if (dx * dx + dy * dy <= 49.0f) under = int(i);
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const ImVec2 c(x_of(pts[i].value), y_of(pts[i].extinction));
    dl->AddCircleFilled(c, 5.0f, rgb_u32(pts[i].color));
    dl->AddCircle(c, 6.0f,
                  int(i) == selected_ ? IM_COL32(255, 255, 0, 255) : IM_COL32(0, 0, 0, 255), 0,
                  1.5f);
  }

  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under >= 0) {
    selected_ = under;
    dragging_ = under;
  }
  if (dragging_ >= 0 && dragging_ < int(pts.size()) && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
    // Between its neighbours: dragging never reorders points, so indices stay valid.
    const std::size_t i = std::size_t(dragging_);
    const double lo = i > 0 ? pts[i - 1].value : 0.0,
                 hi = i + 1 < pts.size() ? pts[i + 1].value : vmax;
    const double v = std::clamp(value_at(mouse.x), lo, hi);
    const float e = ext_at(mouse.y);
    if (v != pts[i].value || e != pts[i].extinction) {
      pts[i].value = v;
      pts[i].extinction = e;
      changed = true;
    }
  } else {
    dragging_ = -1;
  }
  if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && under < 0) {
    const double v = std::round(value_at(mouse.x));
    Color color{1, 1, 1};
    double best = 1e300;
    for (const auto& p : pts)
      if (std::fabs(p.value - v) < best) {
        best = std::fabs(p.value - v);
        color = p.color;
      }
    set_point(tf, v, color, ext_at(mouse.y));
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (pts[i].value == v) selected_ = int(i);
    changed = true;
  }
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && under >= 0 && pts.size() > 1) {
    pts.erase(pts.begin() + under);
    selected_ = -1;
    changed = true;
  }
  ImGui::TextDisabled("drag: move, double-click: add, right-click: remove");

  if (selected_ >= 0 && selected_ < int(pts.size())) {
    auto& p = pts[std::size_t(selected_)];
    ImGui::Text("point %d", selected_);
    const std::size_t i = std::size_t(selected_);
    const double lo = i > 0 ? pts[i - 1].value : 0.0,
                 hi = i + 1 < pts.size() ? pts[i + 1].value : vmax;
    float value = float(p.value);
    if (ImGui::DragFloat("value", &value, 0.5f, float(lo), float(hi), "%.1f")) {
      p.value = std::clamp(double(value), lo, hi);
      changed = true;
    }
    changed = ImGui::ColorEdit3("colour", p.color.data()) || changed;
    if (ImGui::DragFloat("extinction", &p.extinction, 0.001f * std::max(max_extinction_, 1e-3f),
                         0.0f, 1e3f, "%.4g")) {
      p.extinction = std::max(p.extinction, 0.0f);
      changed = true;
    }
  }
  return changed;
}

bool TfEditor::draw_labels(render::TransferFunction& tf) {
  bool changed = false;
  // Every label listed, and every label the histogram counts (8-bit labels: one bin each).
  std::map<uint32_t, uint64_t> rows;
  for (const auto& l : tf.labels) rows[l.value] = 0;
  if (histogram_ && histogram_->bin_width == 1.0)
    for (std::size_t i = 0; i < histogram_->counts.size(); ++i)
      if (histogram_->counts[i] > 0) rows[uint32_t(i)] = histogram_->counts[i];
  const ImGuiTableFlags flags =
      ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY;
  if (ImGui::BeginTable("labels", 5, flags, ImVec2(0, 150))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("label", ImGuiTableColumnFlags_WidthFixed, 45);
    ImGui::TableSetupColumn("voxels", ImGuiTableColumnFlags_WidthFixed, 70);
    ImGui::TableSetupColumn("colour", ImGuiTableColumnFlags_WidthFixed, 40);
    ImGui::TableSetupColumn("opacity", ImGuiTableColumnFlags_WidthStretch);
    ImGui::TableSetupColumn("visible", ImGuiTableColumnFlags_WidthFixed, 45);
    ImGui::TableHeadersRow();
    for (const auto& [value, count] : rows) {
      ImGui::TableNextRow();
      ImGui::PushID(int(value));
      const render::TransferFunction::Label* found = nullptr;
      for (const auto& l : tf.labels)
        if (l.value == value) found = &l;
      render::TransferFunction::Label shown =
          found != nullptr ? *found : render::TransferFunction::Label{};
      if (found == nullptr) {
        shown.value = value;
        shown.extinction = 0.0f;
      }
      ImGui::TableSetColumnIndex(0);
      ImGui::Text("%u", value);
      ImGui::TableSetColumnIndex(1);
      if (count > 0) ImGui::Text("%llu", static_cast<unsigned long long>(count));
      ImGui::TableSetColumnIndex(2);
      Color color = shown.color;
      if (ImGui::ColorEdit3("##colour", color.data(), ImGuiColorEditFlags_NoInputs)) {
        set_label_color(tf, value, color);
        changed = true;
      }
      ImGui::TableSetColumnIndex(3);
      ImGui::SetNextItemWidth(-1);
      float opacity = opacity_of_extinction(shown.extinction);
      if (ImGui::SliderFloat("##opacity", &opacity, 0.0f, 1.0f, "%.3f")) {
        set_label_opacity(tf, value, opacity);
        changed = true;
      }
      ImGui::TableSetColumnIndex(4);
      bool visible = shown.visible;
      if (ImGui::Checkbox("##visible", &visible)) {
        set_label_visible(tf, value, visible);
        changed = true;
      }
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  ImGui::TextDisabled("unlisted labels are transparent; opacity is over one world unit");
  return changed;
}

bool TfEditor::draw_files(render::TransferFunction& tf) {
  bool changed = false;
  ImGui::SetNextItemWidth(-110);
  ImGui::InputText("##path", path_, sizeof path_);
  ImGui::SameLine();
  if (ImGui::Button("Save")) {
    try {
      save_transfer_function(path_, tf);
      message_ = fmt::format("saved {}", path_);
    } catch (const std::exception& e) {
      message_ = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    try {
      render::TransferFunction loaded = load_transfer_function(path_);
      if (loaded.kind != tf.kind) {
        message_ =
            "not loaded: the file's function is for the other kind of data (label / intensity)";
      } else {
        tf = std::move(loaded);
        selected_ = -1;
        max_extinction_ = 0.0f;
        message_ = fmt::format("loaded {}", path_);
        changed = true;
      }
    } catch (const std::exception& e) {
      message_ = e.what();
    }
  }
  ImGui::TextDisabled(".json: the metadata's form; .toml: a scene file's [transfer_function]");
  if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
  return changed;
}

}  // namespace svx::viewer
