#pragma once
// The renderers behind the window: the main database and, for the reconstruction modes it
// cannot draw, companion grid pyramids of the same volume (`--linear DB`, `--nearest DB`;
// split bricks draw only in split mode, grid bricks only in nearest/trilinear,
// render/renderer.h). Each database gets its own Renderer (cache, loader threads), opened the
// first time its mode is chosen, so an unused companion costs nothing; switching back finds
// the earlier renderer's bricks still cached. The transfer function is shared: every renderer
// gets each edit.

#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <vector>

#include "render/renderer.h"

namespace svx::viewer {

struct SessionOptions {
  std::filesystem::path database;
  std::optional<std::filesystem::path> linear;   // trilinear mode
  std::optional<std::filesystem::path> nearest;  // nearest mode
  render::RendererOptions renderer;
};

class RenderSession {
 public:
  // Opens the main database (throws as Renderer does).
  explicit RenderSession(const SessionOptions& options);
  ~RenderSession();

  const DatabaseHeader& header() const { return main().header(); }
  nlohmann::json metadata() const;
  bool has_mode(render::Mode m) const { return source_of(m).has_value(); }
  render::Mode mode() const { return mode_; }
  // Throws InputError when no database of the session can draw `m`, or the companion is not
  // of the same volume.
  void set_mode(render::Mode m);

  void set_transfer_function(const render::TransferFunction& tf);
  const render::TransferFunction& transfer_function() const { return tf_; }

  // settings.params.mode is set to the session's mode.
  render::FrameStats render(render::FrameSettings settings, std::vector<render::Rgba>& image);
  // The same frame into an 8-bit target in the backend's memory (Renderer::render_rgba8: the
  // interop path). Every renderer of a session has the main one's backend kind.
  render::FrameStats render_rgba8(render::FrameSettings settings,
                                  const render::Rgba8Target& target);
  bool renders_rgba8() { return renderers_[0]->backend().renders_rgba8(); }

  render::Renderer& current() { return *renderers_[current_]; }
  const render::Renderer& current() const { return *renderers_[current_]; }
  std::size_t loader_pending() const { return current().loader_pending(); }

 private:
  struct Source {
    std::filesystem::path path;
    Reconstruction reconstruction;
  };
  const render::Renderer& main() const { return *renderers_[0]; }
  std::optional<std::size_t> source_of(render::Mode m) const;

  render::RendererOptions options_;
  std::vector<Source> sources_;                               // [0] = main database
  std::vector<std::unique_ptr<render::Renderer>> renderers_;  // per source, null until used
  std::size_t current_ = 0;
  render::Mode mode_ = render::Mode::kSplit;
  render::TransferFunction tf_;
};

}  // namespace svx::viewer
