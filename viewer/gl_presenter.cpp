#include "viewer/gl_presenter.h"

// Core-profile entry points straight from libGL (glvnd exports the whole GL 4.5 API on Linux),
// so no loader library is needed for the handful of calls made here.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <string>

#include "core/error.h"

namespace svx::viewer {
namespace {

// One triangle covering the screen, from gl_VertexID (no vertex buffer). uv.y runs downwards
// so texture row 0 (the image's top row) lands at the top of the window.
constexpr const char* kVertex = R"(#version 330 core
out vec2 uv;
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  uv = vec2(0.5 * p.x + 0.5, 0.5 - 0.5 * p.y);
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

constexpr const char* kFragment = R"(#version 330 core
in vec2 uv;
out vec4 color;
uniform sampler2D current_frame;
uniform sampler2D previous_frame;
uniform float mix_weight;
void main() {
  vec4 now = texture(current_frame, uv);
  // mix_weight = 1 outside a blend: exactly the current frame, bit for bit.
  color = mix_weight >= 1.0 ? now : mix(texture(previous_frame, uv), now, mix_weight);
}
)";

GLuint compile(GLenum type, const char* text) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok == 0) {
    char log[2048] = {};
    glGetShaderInfoLog(s, GLsizei(sizeof log), nullptr, log);
    glDeleteShader(s);
    throw Error(std::string("viewer: shader does not compile: ") + log);
  }
  return s;
}

}  // namespace

GlPresenter::GlPresenter() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragment);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (ok == 0) throw Error("viewer: shader program does not link");
  u_current_ = glGetUniformLocation(program_, "current_frame");
  u_previous_ = glGetUniformLocation(program_, "previous_frame");
  u_mix_ = glGetUniformLocation(program_, "mix_weight");
  // A core context draws nothing without a bound vertex array, even with no attributes.
  glGenVertexArrays(1, &vao_);
  glGenTextures(2, textures_);
  for (GLuint t : textures_) {
    glBindTexture(GL_TEXTURE_2D, t);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
}

GlPresenter::~GlPresenter() {
  glDeleteTextures(2, textures_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void GlPresenter::upload(const std::vector<uint8_t>& rgba, int width, int height, bool blend,
                         double now) {
  store(rgba.data(), width, height, blend, now);
}

void GlPresenter::upload_buffer(unsigned pixel_buffer, int width, int height, bool blend,
                                double now) {
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, pixel_buffer);
  store(nullptr, width, height, blend, now);
  // Unbound at once: a texture upload made later with a host pointer (ImGui's) would read the
  // pointer as an offset into this buffer.
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
}

void GlPresenter::store(const void* pixels, int width, int height, bool blend, double now) {
  if (blend && has_frame()) {
    // The frame on screen becomes the one faded out; a blend already running is cut short
    // (its current frame stands for what is shown).
    current_ = 1 - current_;
    has_previous_ = true;
    blend_start_ = now;
  } else {
    has_previous_ = false;
  }
  glBindTexture(GL_TEXTURE_2D, textures_[current_]);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (width == width_[current_] && height == height_[current_]) {
    // Same size: overwrite the storage instead of reallocating it every frame.
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
  } else {
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
  }
  width_[current_] = width;
  height_[current_] = height;
}

void GlPresenter::draw(int fb_width, int fb_height, double now) {
  glViewport(0, 0, fb_width, fb_height);
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (!has_frame()) return;
  const bool fading = blending(now);
  const float weight =
      fading ? float(std::clamp((now - blend_start_) / blend_seconds_, 0.0, 1.0)) : 1.0f;
  glUseProgram(program_);
  for (int unit = 0; unit < 2; ++unit) {
    const int which = unit == 0 ? current_ : 1 - current_;
    glActiveTexture(GLenum(GL_TEXTURE0 + unit));
    glBindTexture(GL_TEXTURE_2D, textures_[which]);
    // Exact pixels at the window's size; smooth magnification of reduced-resolution frames.
    const bool exact = width_[which] == fb_width && height_[which] == fb_height;
    const GLint filter = exact ? GL_NEAREST : GL_LINEAR;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  }
  glUniform1i(u_current_, 0);
  glUniform1i(u_previous_, 1);
  glUniform1f(u_mix_, weight);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE0);
  glUseProgram(0);
}

std::vector<uint8_t> GlPresenter::read_back(int fb_width, int fb_height, unsigned gl_read_buffer) {
  std::vector<uint8_t> bottom_up(std::size_t(fb_width) * std::size_t(fb_height) * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GLenum(gl_read_buffer));
  glReadPixels(0, 0, fb_width, fb_height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  // GL rows start at the bottom; images here start at the top.
  std::vector<uint8_t> out(bottom_up.size());
  const std::size_t row = std::size_t(fb_width) * 3;
  for (int y = 0; y < fb_height; ++y)
    std::copy_n(bottom_up.data() + std::size_t(fb_height - 1 - y) * row, row,
                out.data() + std::size_t(y) * row);
  return out;
}

}  // namespace svx::viewer
