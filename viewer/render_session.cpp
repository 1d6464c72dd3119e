#include "viewer/render_session.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "render/render_names.h"

namespace svx::viewer {

using render::Mode;

namespace {

// A companion's reconstruction, read from its header without opening a whole renderer.
Reconstruction reconstruction_of(const std::filesystem::path& p) {
  return DatabaseReader(p).header().reconstruction;
}

}  // namespace

RenderSession::RenderSession(const SessionOptions& o) : options_(o.renderer) {
  renderers_.push_back(std::make_unique<render::Renderer>(o.database, options_));
  sources_.push_back({o.database, renderers_[0]->header().reconstruction});
  // Companions are checked now (a typo fails at start) but their renderers open on first use.
  for (const auto& companion : {o.linear, o.nearest}) {
    if (!companion) continue;
    const Reconstruction r = reconstruction_of(*companion);
    if (r == Reconstruction::kSplit)
      throw InputError(describe(companion->string(),
                                "holds split bricks; --linear / --nearest want a grid pyramid"));
    sources_.push_back({*companion, r});
    renderers_.push_back(nullptr);
  }
  mode_ = renderers_[0]->default_mode();
}

RenderSession::~RenderSession() = default;

nlohmann::json RenderSession::metadata() const {
  return main().database().metadata();
}

std::optional<std::size_t> RenderSession::source_of(Mode m) const {
  // The pyramid built for the mode first, then any database whose bricks the mode can draw.
  const Reconstruction wanted = m == Mode::kSplit     ? Reconstruction::kSplit
                                : m == Mode::kNearest ? Reconstruction::kNearest
                                                      : Reconstruction::kLinear;
  for (std::size_t i = 0; i < sources_.size(); ++i)
    if (sources_[i].reconstruction == wanted) return i;
  if (m == Mode::kSplit) return std::nullopt;
  for (std::size_t i = 0; i < sources_.size(); ++i)
    if (sources_[i].reconstruction != Reconstruction::kSplit) return i;
  return std::nullopt;
}

void RenderSession::set_mode(Mode m) {
  const auto src = source_of(m);
  if (!src)
    throw InputError(
        fmt::format("no database of this session can draw '{}' (give a grid pyramid with --{})",
                    render::mode_name(m), m == Mode::kNearest ? "nearest" : "linear"));
  if (!renderers_[*src]) {
    auto r = std::make_unique<render::Renderer>(sources_[*src].path, options_);
    if (r->header().dims != header().dims)
      throw InputError(describe(sources_[*src].path.string(),
                                "is not of the same volume as the main database (dims differ)"));
    r->set_transfer_function(tf_);
    renderers_[*src] = std::move(r);
  }
  current_ = *src;
  mode_ = m;
}

void RenderSession::set_transfer_function(const render::TransferFunction& tf) {
  tf_ = tf;
  for (auto& r : renderers_)
    if (r) r->set_transfer_function(tf_);
}

render::FrameStats RenderSession::render(render::FrameSettings settings,
                                         std::vector<render::Rgba>& image) {
  settings.params.mode = mode_;
  return current().render(settings, image);
}

render::FrameStats RenderSession::render_rgba8(render::FrameSettings settings,
                                               const render::Rgba8Target& target) {
  settings.params.mode = mode_;
  return current().render_rgba8(settings, target);
}

}  // namespace svx::viewer
