#include "viewer/gl_framebuffer.h"

// Core-profile entry points straight from libGL, as in viewer/gl_presenter.cpp.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

#include "core/error.h"

namespace svx::viewer {

static_assert(GlFramebuffer::kReadBuffer == GL_COLOR_ATTACHMENT0);

GlFramebuffer::GlFramebuffer(int width, int height) {
  glGenFramebuffers(1, &framebuffer_);
  glGenRenderbuffers(1, &colour_);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  resize(width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &colour_);
    glDeleteFramebuffers(1, &framebuffer_);
    throw Error("viewer: the " + std::to_string(width) + "x" + std::to_string(height) +
                " RGBA8 framebuffer object is incomplete (status " + std::to_string(status) + ")");
  }
  const GLenum draw = GL_COLOR_ATTACHMENT0;
  glDrawBuffers(1, &draw);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
}

GlFramebuffer::~GlFramebuffer() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteRenderbuffers(1, &colour_);
  glDeleteFramebuffers(1, &framebuffer_);
}

void GlFramebuffer::resize(int width, int height) {
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }  // earlier errors are not this call's
  glBindRenderbuffer(GL_RENDERBUFFER, colour_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  if (glGetError() != GL_NO_ERROR)
    throw Error("viewer: cannot allocate a " + std::to_string(width) + "x" +
                std::to_string(height) + " RGBA8 renderbuffer");
  width_ = width;
  height_ = height;
}

}  // namespace svx::viewer
