#include "viewer/viewer_app.h"

#include <fmt/format.h>
#include <imgui.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/exit_codes.h"
#include "render/render_flags.h"
#include "render/render_names.h"
#include "render/transfer_resolve.h"
#include "viewer/control_panel.h"
#include "viewer/cuda_gl_buffer.h"
#include "viewer/display_surface.h"
#include "viewer/frame_pixels.h"
#include "viewer/gl_presenter.h"
#include "viewer/glfw_window_surface.h"
#include "viewer/headless_surface.h"
#include "viewer/interaction_script.h"
#include "viewer/render_session.h"
#include "viewer/stats_overlay.h"
#include "viewer/tf_editor.h"
#include "viewer/transfer_edit.h"

namespace svx::viewer {
namespace {

namespace fs = std::filesystem;
using render::Mode;

nlohmann::json vec_json(render::Float3 v) {
  return {v.x, v.y, v.z};
}

// The coarse prefetch when a frame would have holes (ViewerApp::prefetch_coarse): a frame this
// many times smaller, at a pixel tolerance of at least kCoarseTolerance.
constexpr int kCoarseDivisor = 8;
constexpr float kCoarseTolerance = 4.0f;
// How long the UI thread may wait for the coarse cut's bricks before drawing what it has.
constexpr int kCoarseWaitMs = 250;

class ViewerApp {
 public:
  explicit ViewerApp(const ViewerOptions& o);
  ~ViewerApp();
  void run();

 private:
  void open_surface(int width, int height);
  // Input
  void on_key(Key key);
  void handle_input(double now, double dt);
  void camera_changed(double now);
  // Frames
  bool moving(double now) const;
  bool settled(double now) const;  // full resolution, nothing pending, no fade running
  bool final_frame(double now) const;
  void maybe_render(double now);
  void choose_presentation();
  render::FrameStats render_shown(const render::FrameSettings& settings, int w, int h);
  void prefetch_coarse(const render::FrameSettings& fine, int w, int h, double now, bool reduced);
  void log_frame(double now, int w, int h, bool reduced, bool blend, bool presented,
                 float tolerance);
  void build_ui(double now);
  // Script
  void step_script(double now);
  bool begin_command(const ScriptCommand& c, double now);  // true when done at once
  bool command_done(const ScriptCommand& c, double now);
  void apply_tf(const render::TransferFunction& tf);
  void set_mode(Mode m);
  void write_stats(const fs::path& path) const;
  void capture(const fs::path& path, int fb_width, int fb_height);

  ViewerOptions opt_;
  render::RenderSettings settings_;  // the scene file and the flags, as at start
  std::unique_ptr<RenderSession> session_;
  CameraController camera_;
  ViewState state_;
  render::TransferFunction tf_;
  std::unique_ptr<TfEditor> editor_;
  std::vector<Mode> modes_;

  std::unique_ptr<DisplaySurface> surface_;  // the window, or headless (viewer/display_surface.h)
  bool imgui_ready_ = false;
  std::unique_ptr<GlPresenter> presenter_;
  std::unique_ptr<CudaGlBuffer> interop_;  // null: frames go through host memory
  std::string presentation_;               // which path, for the overlay and `stats`

  // Frame state
  std::vector<uint8_t> frame8_;             // the host path's frame, 8-bit RGBA
  std::vector<render::Rgba> coarse_image_;  // the coarse prefetch's frame (not shown)
  render::FrameStats last_;
  int last_width_ = 0, last_height_ = 0;
  bool last_reduced_ = false;
  bool presented_complete_ = true;     // the frame on screen drew its whole cut
  bool dirty_ = true;                  // camera, transfer function or settings changed
  bool view_changed_ = true;           // camera or settings changed since the last render
  double last_camera_change_ = -1e30;  // or of a dragged UI edit: frames are reduced meanwhile
  uint64_t loader_done_at_render_ = 0;
  uint64_t frames_rendered_ = 0;
  uint64_t frames_presented_ = 0;
  double last_present_ = 0.0, present_ms_ = 0.0;
  nlohmann::json frame_log_ = nlohmann::json::array();
  // From the start (the constructor, before the database opens) to the first frame presented
  // and to the first final frame (settled, complete, loader idle): seconds, < 0 until then.
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double first_presented_s_ = -1.0, first_final_s_ = -1.0;

  // Input state
  double cursor_x_ = 0.0, cursor_y_ = 0.0;
  bool dragging_ = false;
  double scroll_ = 0.0;
  bool key_screenshot_ = false;
  int key_shots_ = 0;
  bool quit_ = false;

  // Script state
  std::vector<ScriptCommand> script_;
  std::size_t pc_ = 0;
  bool waiting_ = false;
  double wait_start_ = 0.0;
  uint64_t wait_frames_ = 0;
  std::optional<fs::path> script_shot_;
  bool script_shot_window_ = false;  // with the UI (screenshot_window)
  bool script_shot_done_ = false;
};

ViewerApp::ViewerApp(const ViewerOptions& o) : opt_(o) {
  if (o.headless && o.script.empty())
    throw InputError("--headless needs a --script (there is no input without a display)");
  settings_ = render::load_render_settings(o.render);      // the scene file, then the flags
  if (!o.script.empty()) script_ = load_script(o.script);  // a bad script fails before the window

  SessionOptions so;
  so.database = settings_.database;
  if (!o.linear.empty()) so.linear = o.linear;
  if (!o.nearest.empty()) so.nearest = o.nearest;
  so.renderer = settings_.renderer;
  session_ = std::make_unique<RenderSession>(so);
  for (Mode m : {Mode::kSplit, Mode::kNearest, Mode::kTrilinear})
    if (session_->has_mode(m)) modes_.push_back(m);

  const DatabaseHeader& h = session_->header();
  camera_ = CameraController(render::volume_geometry(h).extent);
  camera_.set_key(settings_.camera.keyframes.front());

  const nlohmann::json meta = session_->metadata();
  tf_ = render::resolve_transfer_function(settings_.transfer, h, meta, settings_.database);
  session_->set_transfer_function(tf_);
  editor_ = std::make_unique<TfEditor>(histogram_from_metadata(meta), int(h.value_bits),
                                       "transfer_function.json");

  state_.draw = settings_.draw;
  state_.depth_count = int(h.depth_count);
  if (state_.draw.level) render::checked_level(*state_.draw.level, h, "--level");
  state_.ui_visible = !o.hide_ui;
  state_.motion_scale = o.motion_scale;
  set_mode(settings_.draw.mode.value_or(session_->mode()));

  open_surface(settings_.image.width, settings_.image.height);
}

ViewerApp::~ViewerApp() {
  interop_.reset();  // GL objects: while the context exists
  presenter_.reset();
  if (imgui_ready_) {
    ImGui_ImplOpenGL3_Shutdown();
    surface_->imgui_shutdown();
    ImGui::DestroyContext();
  }
  surface_.reset();  // last: the GL context
}

void ViewerApp::open_surface(int width, int height) {
  if (opt_.headless) {
    // The EGL device that is the CUDA device the backend renders on, so interop can work.
    const int cuda = session_->renders_rgba8() ? current_cuda_device() : -1;
    surface_ = open_headless_surface(width, height, cuda);
    std::cerr << "svx-view: headless, " << surface_->description() << "\n";
  } else {
    SurfaceEvents events;
    events.scroll = [this](double dy) {
      if (!ImGui::GetIO().WantCaptureMouse) scroll_ += dy;
    };
    events.key = [this](Key k) {
      if (!ImGui::GetIO().WantCaptureKeyboard) on_key(k);
    };
    surface_ =
        open_glfw_window(width, height, "svx view: " + settings_.database.filename().string(),
                         opt_.vsync, std::move(events));
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's working directory
  ImGui::StyleColorsDark();
  surface_->imgui_init();
  ImGui_ImplOpenGL3_Init("#version 330 core");
  imgui_ready_ = true;
  presenter_ = std::make_unique<GlPresenter>();
  presenter_->set_blend_seconds(opt_.blend_ms * 1e-3);
  choose_presentation();
  const PointerState p = surface_->pointer();
  cursor_x_ = p.x;
  cursor_y_ = p.y;
}

void ViewerApp::on_key(Key key) {
  const double now = surface_->time();
  switch (key) {
    case Key::kQuit:
      quit_ = true;
      break;
    case Key::kToggleUi:
      state_.ui_visible = !state_.ui_visible;
      break;
    case Key::kScreenshot:
      key_screenshot_ = true;
      break;
    case Key::kOrbitMode:
      state_.camera_mode = CameraMode::kOrbit;
      break;
    case Key::kFlyMode:
      state_.camera_mode = CameraMode::kFly;
      break;
    case Key::kResetCamera:
      camera_.set_key(settings_.camera.keyframes.front());
      camera_changed(now);
      break;
  }
}

void ViewerApp::camera_changed(double now) {
  dirty_ = true;
  view_changed_ = true;
  last_camera_change_ = now;
}

void ViewerApp::handle_input(double now, double dt) {
  const PointerState p = surface_->pointer();
  const double dx = p.x - cursor_x_, dy = p.y - cursor_y_;
  cursor_x_ = p.x;
  cursor_y_ = p.y;
  const ImGuiIO& io = ImGui::GetIO();
  int fb_w = 1, fb_h = 1;
  surface_->framebuffer_size(fb_w, fb_h);
  const bool left = p.left, right = p.right, middle = p.middle, shift = p.shift;
  // A drag that starts over the UI belongs to the UI until the buttons are released.
  if (!left && !right && !middle)
    dragging_ = false;
  else if (!dragging_ && !io.WantCaptureMouse)
    dragging_ = true;
  if (dragging_ && (dx != 0.0 || dy != 0.0)) {
    const float fx = float(dx), fy = float(dy);
    if (right || (left && shift)) {
      camera_.pan(-fx / float(std::max(fb_h, 1)), fy / float(std::max(fb_h, 1)));
    } else if (middle) {
      camera_.zoom(std::pow(1.01f, -fy));
    } else if (state_.camera_mode == CameraMode::kOrbit) {
      camera_.orbit(-0.3f * fx, 0.3f * fy);
    } else {
      camera_.look(-0.2f * fx, 0.2f * fy);
    }
    camera_changed(now);
  }
  if (scroll_ != 0.0) {
    if (state_.camera_mode == CameraMode::kOrbit) {
      camera_.zoom(std::pow(1.1f, float(scroll_)));
    } else {
      camera_.fly(0.05f * camera_.diagonal() * float(scroll_), 0.0f, 0.0f);
    }
    scroll_ = 0.0;
    camera_changed(now);
  }
  if (state_.camera_mode == CameraMode::kFly && !io.WantCaptureKeyboard) {
    const float speed = camera_.diagonal() * 0.4f * float(dt) * (shift ? 4.0f : 1.0f);
    const FlyKeys keys = surface_->fly_keys();
    const float f = keys.forward, r = keys.right, u = keys.up;
    if (f != 0.0f || r != 0.0f || u != 0.0f) {
      camera_.fly(f * speed, r * speed, u * speed);
      camera_changed(now);
    }
  }
}

bool ViewerApp::moving(double now) const {
  return dragging_ || now - last_camera_change_ < opt_.settle_ms * 1e-3;
}

bool ViewerApp::settled(double now) const {
  int fb_w = 0, fb_h = 0;
  surface_->framebuffer_size(fb_w, fb_h);
  return presenter_->has_frame() && !dirty_ && !moving(now) && last_width_ == fb_w &&
         last_height_ == fb_h && !presenter_->blending(now);
}

bool ViewerApp::final_frame(double now) const {
  return settled(now) && last_.settled && session_->loader_pending() == 0;
}

void ViewerApp::maybe_render(double now) {
  int fb_w = 0, fb_h = 0;
  surface_->framebuffer_size(fb_w, fb_h);
  if (fb_w <= 0 || fb_h <= 0) return;  // minimised
  const bool reduced = moving(now) && state_.motion_scale < 1.0f;
  const float scale = reduced ? state_.motion_scale : 1.0f;
  const int w = std::max(1, int(std::lround(float(fb_w) * scale)));
  const int h = std::max(1, int(std::lround(float(fb_h) * scale)));
  const render::LoaderCounters lc = session_->current().loader_counters();
  const uint64_t loader_done = lc.loaded + lc.missing + lc.errors;
  const bool streaming =
      !last_.settled && (loader_done != loader_done_at_render_ || session_->loader_pending() == 0);
  const bool resized = w != last_width_ || h != last_height_;
  if (!dirty_ && !resized && !streaming && presenter_->has_frame()) return;

  render::FrameSettings settings = render::frame_settings(
      state_.draw, camera_.view(w, h), session_->mode(), session_->header(), "level");
  settings.wait_complete = false;  // progressive: a coarse cut at once, refined as bricks arrive
  settings.count_steps = false;
  last_ = render_shown(settings, w, h);
  if (last_.holes > 0) {
    log_frame(now, w, h, reduced, false, false, settings.cut.pixel_tolerance);
    prefetch_coarse(settings, w, h, now, reduced);
    last_ = render_shown(settings, w, h);
  }
  const render::LoaderCounters after = session_->current().loader_counters();
  loader_done_at_render_ = after.loaded + after.missing + after.errors;
  // Fade in refinements of an unchanged view (bricks arrived, or full resolution after a
  // move); camera moves and edits show at once.
  // (The frame on screen being incomplete means this one is a refinement of it, even when its
  // bricks were uploaded by an earlier render.)
  const bool refined = !presented_complete_ || last_.bricks_uploaded > 0 || resized;
  const bool blend = presenter_->has_frame() && !view_changed_ && !dirty_ && refined;
  presented_complete_ = last_.settled;
  if (interop_) {
    presenter_->upload_buffer(interop_->gl_buffer(), w, h, blend, now);
  } else {
    presenter_->upload(frame8_, w, h, blend, now);
  }
  log_frame(now, w, h, reduced, blend, true, settings.cut.pixel_tolerance);
  ++frames_rendered_;
  last_width_ = w;
  last_height_ = h;
  last_reduced_ = reduced;
  dirty_ = false;
  view_changed_ = false;
}

void ViewerApp::choose_presentation() {
  // The interop path where it can work (CUDA backend, GL context on the CUDA device); the host
  // path otherwise, with the reason in the overlay. Both show the same bytes.
  if (!session_->renders_rgba8()) {
    presentation_ = "host copy (" + session_->current().backend().name() + " backend)";
    return;
  }
  if (!opt_.interop) {
    presentation_ = "host copy (--no-interop)";
    return;
  }
  try {
    interop_ = std::make_unique<CudaGlBuffer>();
    presentation_ = "CUDA-GL interop (pixel buffer)";
  } catch (const InteropError& e) {
    presentation_ = std::string("host copy: ") + e.what();
    std::cerr << "svx-view: CUDA-OpenGL interop unavailable, frames go through host memory: "
              << e.what() << "\n";
  }
}

render::FrameStats ViewerApp::render_shown(const render::FrameSettings& settings, int w, int h) {
  if (interop_) {
    try {
      render::FrameStats stats;
      const render::Float3 bg{settings_.image.background[0], settings_.image.background[1],
                              settings_.image.background[2]};
      interop_->fill(w, h, bg, [&](const render::Rgba8Target& target) {
        stats = session_->render_rgba8(settings, target);
      });
      return stats;
    } catch (const InteropError& e) {
      // The buffer could not be mapped or grown: this frame and the rest take the host path.
      interop_.reset();
      presentation_ = std::string("host copy: ") + e.what();
      std::cerr << "svx-view: CUDA-OpenGL interop failed, falling back to host memory: " << e.what()
                << "\n";
    }
  }
  // The host path: the backend composites (on the device for CUDA) and hands over 8-bit pixels.
  frame8_.resize(std::size_t(w) * std::size_t(h) * 4);
  const render::Float3 bg{settings_.image.background[0], settings_.image.background[1],
                          settings_.image.background[2]};
  return session_->render_rgba8(settings, {frame8_.data(), 4 * std::size_t(w), bg, true});
}

void ViewerApp::prefetch_coarse(const render::FrameSettings& fine, int w, int h, double now,
                                bool reduced) {
  // Leaves with nothing resident to stand in for them (a cold cache, a region never seen, a new
  // mode) would draw as empty space: the renderer requests only the cut's own bricks. So fetch
  // a coarse cut first — the cut of a frame kCoarseDivisor times smaller, whose cells may
  // project kCoarseDivisor × max(kCoarseTolerance, 2 × tolerance) pixels at full size: the root
  // or a few bricks, and the kernel of so small a frame costs nothing. Its bricks are ancestors
  // of the fine cut's, so the fine frame drawn next stands in from them where its own bricks
  // are still loading. Progressive renders while they load, not a waiting one: a waiting render
  // discards delivered bricks it does not need, and the fine bricks are arriving too.
  render::FrameSettings quick = fine;
  const int qw = std::max(1, w / kCoarseDivisor), qh = std::max(1, h / kCoarseDivisor);
  quick.camera = camera_.view(qw, qh);
  quick.cut.pixel_tolerance = std::max(kCoarseTolerance, 2.0f * fine.cut.pixel_tolerance);
  quick.level.reset();  // a forced level is drawn by the fine frame; the stand-ins are coarse
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(kCoarseWaitMs);
  for (;;) {
    last_ = session_->render(quick, coarse_image_);
    if (last_.settled || std::chrono::steady_clock::now() > give_up) break;
    while (session_->loader_pending() > 0 && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  log_frame(now, qw, qh, reduced, false, false, quick.cut.pixel_tolerance);
}

void ViewerApp::log_frame(double now, int w, int h, bool reduced, bool blend, bool presented,
                          float tolerance) {
  frame_log_.push_back({{"frame", frame_log_.size()},
                        {"time_s", now},
                        {"presented", presented},
                        {"tolerance", tolerance},
                        {"width", w},
                        {"height", h},
                        {"reduced", reduced},
                        {"blend", blend},
                        {"frame_ms", last_.seconds * 1e3},
                        {"complete", last_.complete},
                        {"uploaded", last_.bricks_uploaded},
                        {"stand_ins", last_.stand_ins},
                        {"holes", last_.holes},
                        {"brick_leaves", last_.cut.brick_leaves},
                        {"loaded", last_.loader.loaded},
                        {"bytes_read", last_.loader.bytes}});
}

void ViewerApp::apply_tf(const render::TransferFunction& tf) {
  tf_ = tf;
  session_->set_transfer_function(tf_);
  dirty_ = true;  // the next frame shows it; no blend (an edit is not a refinement)
  view_changed_ = true;
}

void ViewerApp::set_mode(Mode m) {
  session_->set_mode(m);
  state_.draw.mode = m;
  dirty_ = true;
  view_changed_ = true;
}

void ViewerApp::build_ui(double now) {
  OverlayInfo info;
  info.last = last_;
  info.present_ms = present_ms_;
  info.loader_pending = session_->loader_pending();
  info.frame_width = last_width_;
  info.frame_height = last_height_;
  info.reduced = last_reduced_;
  info.blending = presenter_->blending(now);
  info.mode = render::mode_name(state_.mode());
  info.presentation = presentation_.c_str();
  draw_stats_overlay(info);
  const PanelResult r = draw_control_panel(state_, modes_);
  if (r.settings_changed) {
    dirty_ = true;
    view_changed_ = true;
  }
  if (r.mode_requested) set_mode(r.requested_mode);
  if (r.reset_camera) {
    camera_.set_key(settings_.camera.keyframes.front());
    camera_changed(now);
  }
  if (r.screenshot) key_screenshot_ = true;
  render::TransferFunction edited = tf_;
  const bool tf_edited = editor_->draw(edited);
  if (tf_edited) apply_tf(edited);
  // While a slider or a control point is being dragged, edits come every frame: render them at
  // the moving resolution, as camera drags are (full size once the widget is let go).
  if ((tf_edited || r.settings_changed) && ImGui::IsAnyItemActive()) last_camera_change_ = now;
}

// ---- script ----

[[noreturn]] void script_fail(const ScriptCommand& c, const std::string& what) {
  throw InputError(fmt::format("{}: {}", c.source, what));
}

bool ViewerApp::begin_command(const ScriptCommand& c, double now) {
  const auto& n = c.numbers;
  auto f = [&](std::size_t i) { return float(n[i]); };
  auto color = [&](std::size_t i) { return Color{f(i), f(i + 1), f(i + 2)}; };
  auto need_kind = [&](ValueKind k) {
    if (tf_.kind != k)
      script_fail(c, k == ValueKind::kLabel ? "this database holds intensities: use 'tf point'"
                                            : "this database holds labels: use 'tf label'");
  };
  switch (c.kind) {
    case CommandKind::kSize:
      surface_->request_size(int(n[0]), int(n[1]));
      return false;
    case CommandKind::kCameraOrbit:
      camera_.set_orbit(f(0), f(1), f(2));
      break;
    case CommandKind::kCameraLook:
      camera_.set_look_at({f(0), f(1), f(2)}, {f(3), f(4), f(5)},
                          n.size() > 6 ? f(6) : camera_.fov());
      break;
    case CommandKind::kCameraReset:
      camera_.set_key(settings_.camera.keyframes.front());
      break;
    case CommandKind::kOrbit:
      camera_.orbit(f(0), f(1));
      break;
    case CommandKind::kZoom:
      camera_.zoom(f(0));
      break;
    case CommandKind::kPan:
      camera_.pan(f(0), f(1));
      break;
    case CommandKind::kLook:
      camera_.look(f(0), f(1));
      break;
    case CommandKind::kFly: {
      const float d = camera_.diagonal();
      camera_.fly(f(0) * d, n.size() > 1 ? f(1) * d : 0.0f, n.size() > 2 ? f(2) * d : 0.0f);
      break;
    }
    case CommandKind::kCameraMode:
      state_.camera_mode = c.text == "fly" ? CameraMode::kFly : CameraMode::kOrbit;
      return true;
    case CommandKind::kTfPoint: {
      need_kind(ValueKind::kIntensity);
      render::TransferFunction t = tf_;
      set_point(t, n[0], color(1), f(4));
      apply_tf(t);
      return true;
    }
    case CommandKind::kTfRemove: {
      need_kind(ValueKind::kIntensity);
      render::TransferFunction t = tf_;
      if (!remove_point(t, n[0]))
        script_fail(c, fmt::format("no control point at {} (or it is the last one)", n[0]));
      apply_tf(t);
      return true;
    }
    case CommandKind::kTfLabel: {
      need_kind(ValueKind::kLabel);
      render::TransferFunction t = tf_;
      set_label_color(t, uint32_t(n[0]), color(1));
      if (n.size() > 4) set_label_opacity(t, uint32_t(n[0]), f(4));
      apply_tf(t);
      return true;
    }
    case CommandKind::kTfOpacity: {
      need_kind(ValueKind::kLabel);
      render::TransferFunction t = tf_;
      set_label_opacity(t, uint32_t(n[0]), f(1));
      apply_tf(t);
      return true;
    }
    case CommandKind::kTfVisible: {
      need_kind(ValueKind::kLabel);
      render::TransferFunction t = tf_;
      set_label_visible(t, uint32_t(n[0]), n[1] != 0.0);
      apply_tf(t);
      return true;
    }
    case CommandKind::kTfLoad: {
      render::TransferFunction t = load_transfer_function(c.text);
      need_kind(t.kind);
      apply_tf(t);
      return true;
    }
    case CommandKind::kTfSave:
      save_transfer_function(c.text, tf_);
      return true;
    case CommandKind::kTolerance:
      state_.draw.cut.pixel_tolerance = f(0);
      dirty_ = view_changed_ = true;
      return true;
    case CommandKind::kLevel: {
      const int level = int(c.numbers[0]), depths = int(session_->header().depth_count);
      if (level >= depths)
        script_fail(c, fmt::format("level {}: the database's levels are depths 0 (root) to {} "
                                   "(leaves)",
                                   level, depths - 1));
      state_.draw.level = level < 0 ? std::nullopt : std::optional<int>(level);
      dirty_ = view_changed_ = true;
      return true;
    }
    case CommandKind::kReconstruction: {
      const Mode m = render::parse_mode(c.text, "reconstruction");  // checked by load_script
      if (!session_->has_mode(m))
        script_fail(
            c,
            fmt::format("no database of this session draws '{}' (start with --linear / --nearest)",
                        c.text));
      set_mode(m);
      return true;
    }
    case CommandKind::kEffects:
      state_.draw.effects = render::parse_effects(c.text);
      dirty_ = view_changed_ = true;
      return true;
    case CommandKind::kUi:
      state_.ui_visible = n[0] != 0.0;
      return true;
    case CommandKind::kStats:
      write_stats(c.text);
      return true;
    case CommandKind::kQuit:
      quit_ = true;
      return true;
    case CommandKind::kScreenshot:
    case CommandKind::kScreenshotWindow:
      script_shot_ = fs::path(c.text);
      script_shot_window_ = c.kind == CommandKind::kScreenshotWindow;
      script_shot_done_ = false;
      return false;
    case CommandKind::kWaitForBricks:
    case CommandKind::kFrames:
    case CommandKind::kSleep:
      return false;
  }
  camera_changed(now);  // the camera commands fall through to here
  return true;
}

bool ViewerApp::command_done(const ScriptCommand& c, double now) {
  const double waited = now - wait_start_;
  switch (c.kind) {
    case CommandKind::kSize: {
      int w = 0, h = 0;
      surface_->window_size(w, h);
      if (w == int(c.numbers[0]) && h == int(c.numbers[1])) return true;
      if (waited > 5.0)
        script_fail(c, fmt::format("the window did not take the size {}x{} (it is {}x{})",
                                   c.numbers[0], c.numbers[1], w, h));
      return false;
    }
    case CommandKind::kWaitForBricks:
      if (final_frame(now)) return true;
      if (waited > c.numbers[0])
        script_fail(c, fmt::format("bricks still streaming after {} s ({} pending)", c.numbers[0],
                                   session_->loader_pending()));
      return false;
    case CommandKind::kScreenshot:
    case CommandKind::kScreenshotWindow:
      if (script_shot_done_) return true;
      if (waited > 30.0) script_fail(c, "the frame did not settle within 30 s");
      return false;
    case CommandKind::kFrames:
      return frames_presented_ - wait_frames_ >= uint64_t(c.numbers[0]);
    case CommandKind::kSleep:
      return waited * 1e3 >= c.numbers[0];
    default:
      return true;
  }
}

void ViewerApp::step_script(double now) {
  while (pc_ < script_.size() && !quit_) {
    const ScriptCommand& c = script_[pc_];
    if (!waiting_) {
      if (begin_command(c, now)) {
        ++pc_;
        continue;
      }
      waiting_ = true;
      wait_start_ = now;
      wait_frames_ = frames_presented_;
    }
    if (!command_done(c, now)) return;
    waiting_ = false;
    ++pc_;
  }
}

void ViewerApp::write_stats(const fs::path& path) const {
  int ww = 0, wh = 0;
  surface_->window_size(ww, wh);
  const render::LoaderCounters lc = session_->current().loader_counters();
  nlohmann::json j = {
      {"last_frame", render::to_json(last_)},
      {"loader",
       {{"requested", lc.requested},
        {"loaded", lc.loaded},
        {"bytes_read", lc.bytes},
        {"missing", lc.missing}}},
      {"loader_pending", session_->loader_pending()},
      {"frames_rendered", frames_rendered_},
      {"frames_presented", frames_presented_},
      {"window", {ww, wh}},
      {"frame_size", {last_width_, last_height_}},
      {"mode", render::mode_name(state_.mode())},
      {"presentation", presentation_},
      {"surface", surface_->description()},
      {"first_presented_s", first_presented_s_},
      {"first_final_s", first_final_s_},
      {"time_s", surface_->time()},  // the frame log's clock
      {"effects", render::effects_name(state_.draw.effects)},
      {"pixel_tolerance", state_.draw.cut.pixel_tolerance},
      {"level", state_.draw.level.value_or(-1)},
      {"camera",
       {{"eye", vec_json(camera_.eye())},
        {"target", vec_json(camera_.target())},
        {"azimuth", camera_.azimuth()},
        {"elevation", camera_.elevation()},
        {"distance", camera_.distance()},
        {"fov", camera_.fov()}}},
      {"transfer_function", tf_.to_json()},
  };
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw IoError(path.string() + ": cannot write stats");
}

void ViewerApp::capture(const fs::path& path, int fb_width, int fb_height) {
  write_rgb8_png(path, GlPresenter::read_back(fb_width, fb_height, surface_->read_buffer()),
                 fb_width, fb_height);
  std::cerr << fmt::format("svx-view: screenshot {} ({}x{})\n", path.string(), fb_width, fb_height);
}

void ViewerApp::run() {
  // The frame log is written however the loop ends (a failed script command included).
  struct LogWriter {
    const ViewerApp& app;
    ~LogWriter() noexcept(false) {
      if (app.opt_.frame_log.empty()) return;
      std::ofstream out(app.opt_.frame_log);
      out << app.frame_log_.dump(1) << "\n";
      if (!out && std::uncaught_exceptions() == 0)
        throw IoError(app.opt_.frame_log + ": cannot write the frame log");
    }
  } log_writer{*this};
  double previous = surface_->time();
  last_present_ = previous;
  while (!quit_ && !surface_->close_requested()) {
    double now = surface_->time();
    const double iteration_start = now;
    step_script(now);
    // Headless there is nothing more to drive the viewer: the end of the script ends it.
    if (opt_.headless && pc_ >= script_.size()) quit_ = true;
    if (quit_) break;
    // Sleep in the event wait while nothing changes; poll while frames are due.
    const bool busy = dirty_ || moving(now) || presenter_->blending(now) || !last_.settled ||
                      pc_ < script_.size();
    if (busy) {
      surface_->poll_events();
      if (!dirty_ && !moving(now) && !presenter_->blending(now))
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    } else {
      surface_->wait_events(0.25);
    }
    now = surface_->time();
    handle_input(now, now - previous);
    previous = now;

    ImGui_ImplOpenGL3_NewFrame();
    surface_->imgui_new_frame();
    ImGui::NewFrame();
    if (state_.ui_visible) build_ui(now);
    ImGui::Render();

    const uint64_t rendered_before = frames_rendered_;
    maybe_render(now);
    int fb_w = 0, fb_h = 0;
    surface_->framebuffer_size(fb_w, fb_h);
    presenter_->draw(fb_w, fb_h, now);
    // Screenshots are read back before the UI is drawn: the rendered frame itself.
    const bool shoot = script_shot_ && !script_shot_done_ && settled(now);
    if (shoot && !script_shot_window_) capture(*script_shot_, fb_w, fb_h);
    if (key_screenshot_) {
      key_screenshot_ = false;
      capture(fs::path(opt_.screenshot_dir) / fmt::format("svx-view-{:04d}.png", key_shots_++),
              fb_w, fb_h);
    }
    if (state_.ui_visible) ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (shoot && script_shot_window_) capture(*script_shot_, fb_w, fb_h);
    if (shoot) {
      script_shot_done_ = true;
      script_shot_.reset();
    }
    surface_->present();
    ++frames_presented_;
    present_ms_ = (now - last_present_) * 1e3;
    last_present_ = now;
    // The whole iteration that showed a new frame (script, input, UI, render, upload, draw,
    // present): the frame time a user sees, beside the renderer's own `frame_ms`.
    const double done = surface_->time();
    if (frames_rendered_ > rendered_before && !frame_log_.empty())
      frame_log_.back()["loop_ms"] = (done - iteration_start) * 1e3;
    const double since_start =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (first_presented_s_ < 0.0 && presenter_->has_frame()) first_presented_s_ = since_start;
    if (first_final_s_ < 0.0 && final_frame(done)) first_final_s_ = since_start;
  }
}

}  // namespace

int run_viewer(const ViewerOptions& options) {
  ViewerApp app(options);
  app.run();
  return exit_code::kOk;
}

}  // namespace svx::viewer
