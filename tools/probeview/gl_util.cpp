// SPDX-License-Identifier: Apache-2.0
#include "gl_util.h"

#include <cmath>
#include <cstring>
#include <numbers>

#include "shader_library.h"

namespace probe::view {

// ---------------------------------------------------------------------------------------------
// Programs

GlProgram::~GlProgram() {
    if (m_id) glDeleteProgram(m_id);
}

GlProgram& GlProgram::operator=(GlProgram&& o) noexcept {
    if (this != &o) {
        if (m_id) glDeleteProgram(m_id);
        m_id = o.m_id;
        o.m_id = 0;
    }
    return *this;
}

static Result<GLuint> compileStage(GLenum stage, std::string_view name, const std::vector<std::string>& defines) {
    auto src = expandShader(name, defines);
    if (!src) return src.error();
    GLuint s = glCreateShader(stage);
    if (!s) return makeError(ErrorCode::InvalidArgument, "glCreateShader failed (no current GL context?)");
    const char* text = src->c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096] = {0};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        glDeleteShader(s);
        return makeError(ErrorCode::InvalidArgument, "shader " + std::string(name) + " does not compile: " + log);
    }
    return s;
}

Result<GlProgram> GlProgram::build(std::string_view vert, std::string_view frag,
                                   const std::vector<std::string>& defines) {
    auto vs = compileStage(GL_VERTEX_SHADER, vert, defines);
    if (!vs) return vs.error();
    auto fs = compileStage(GL_FRAGMENT_SHADER, frag, defines);
    if (!fs) {
        glDeleteShader(*vs);
        return fs.error();
    }
    GlProgram p;
    p.m_id = glCreateProgram();
    glAttachShader(p.m_id, *vs);
    glAttachShader(p.m_id, *fs);
    glBindAttribLocation(p.m_id, 0, "a_position");
    glBindAttribLocation(p.m_id, 1, "a_normal");
    glBindAttribLocation(p.m_id, 2, "a_uv");
    glLinkProgram(p.m_id);
    glDeleteShader(*vs);
    glDeleteShader(*fs);
    GLint ok = 0;
    glGetProgramiv(p.m_id, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096] = {0};
        glGetProgramInfoLog(p.m_id, sizeof log, nullptr, log);
        return makeError(ErrorCode::InvalidArgument,
                         "program " + std::string(vert) + " + " + std::string(frag) + " does not link: " + log);
    }
    return p;
}

// ---------------------------------------------------------------------------------------------
// Render targets

GlTarget::GlTarget(int width, int height, const std::vector<GLenum>& color_formats) : m_w(width), m_h(height) {
    glGenFramebuffers(1, &m_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    m_color.resize(color_formats.size());
    glGenTextures(GLsizei(m_color.size()), m_color.data());
    for (size_t i = 0; i < m_color.size(); ++i) {
        glBindTexture(GL_TEXTURE_2D, m_color[i]);
        GLenum fmt = color_formats[i] == GL_R32F ? GL_RED : GL_RGBA;
        glTexImage2D(GL_TEXTURE_2D, 0, GLint(color_formats[i]), width, height, 0, fmt, GL_FLOAT, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GLenum(GL_COLOR_ATTACHMENT0 + i), GL_TEXTURE_2D, m_color[i], 0);
    }
    glGenRenderbuffers(1, &m_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, m_depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m_depth);
}

GlTarget::~GlTarget() {
    if (!m_color.empty()) glDeleteTextures(GLsizei(m_color.size()), m_color.data());
    if (m_depth) glDeleteRenderbuffers(1, &m_depth);
    if (m_fbo) glDeleteFramebuffers(1, &m_fbo);
}

void GlTarget::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    glViewport(0, 0, m_w, m_h);
    std::vector<GLenum> bufs;
    for (size_t i = 0; i < m_color.size(); ++i) bufs.push_back(GLenum(GL_COLOR_ATTACHMENT0 + i));
    glDrawBuffers(GLsizei(bufs.size()), bufs.data());
}

void GlTarget::clear(const std::vector<glm::vec4>& values) const {
    bind();
    for (size_t i = 0; i < m_color.size() && i < values.size(); ++i) glClearBufferfv(GL_COLOR, GLint(i), &values[i][0]);
    const float one = 1.0f;
    glClearBufferfv(GL_DEPTH, 0, &one);
}

bool GlTarget::complete() const {
    glBindFramebuffer(GL_FRAMEBUFFER, m_fbo);
    return glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

std::vector<float> GlTarget::read(int attachment, int channels, bool top_first) const {
    glFinish();
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_fbo);
    glReadBuffer(GLenum(GL_COLOR_ATTACHMENT0 + attachment));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<float> gl_rows(size_t(m_w) * m_h * channels);
    glReadPixels(0, 0, m_w, m_h, channels == 1 ? GL_RED : GL_RGBA, GL_FLOAT, gl_rows.data());
    if (!top_first) return gl_rows;
    // GL's first row is the bottom of the image (NDC y = -1): flip to image order.
    std::vector<float> out(gl_rows.size());
    size_t row = size_t(m_w) * channels;
    for (int y = 0; y < m_h; ++y)
        std::memcpy(&out[size_t(y) * row], &gl_rows[size_t(m_h - 1 - y) * row], row * sizeof(float));
    return out;
}

// ---------------------------------------------------------------------------------------------
// Meshes

GlMesh::GlMesh(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
               const std::vector<glm::vec2>& uvs, const std::vector<unsigned>& indices)
    : m_count(GLsizei(indices.size())) {
    glGenVertexArrays(1, &m_vao);
    glBindVertexArray(m_vao);
    glGenBuffers(4, m_buf);
    auto attrib = [&](int i, const void* data, size_t bytes, int comps) {
        glBindBuffer(GL_ARRAY_BUFFER, m_buf[i]);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
        glEnableVertexAttribArray(GLuint(i));
        glVertexAttribPointer(GLuint(i), comps, GL_FLOAT, GL_FALSE, 0, nullptr);
    };
    attrib(0, positions.data(), positions.size() * sizeof(glm::vec3), 3);
    if (!normals.empty())
        attrib(1, normals.data(), normals.size() * sizeof(glm::vec3), 3);
    else
        glVertexAttrib3f(1, 0.0f, 0.0f, 1.0f);
    if (!uvs.empty())
        attrib(2, uvs.data(), uvs.size() * sizeof(glm::vec2), 2);
    else
        glVertexAttrib2f(2, 0.0f, 0.0f);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m_buf[3]);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(unsigned)), indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
}

GlMesh::~GlMesh() {
    glDeleteBuffers(4, m_buf);
    if (m_vao) glDeleteVertexArrays(1, &m_vao);
}

void GlMesh::draw() const {
    glBindVertexArray(m_vao);
    glDrawElements(GL_TRIANGLES, m_count, GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
}

void GlMesh::drawRange(size_t first, size_t count) const {
    glBindVertexArray(m_vao);
    glDrawElements(GL_TRIANGLES, GLsizei(count), GL_UNSIGNED_INT,
                   reinterpret_cast<const void*>(first * sizeof(unsigned)));
    glBindVertexArray(0);
}

// ---------------------------------------------------------------------------------------------
// Textures

GlTexture::GlTexture(int width, int height, int channels, const float* data, bool linear, bool repeat_s) {
    glGenTextures(1, &m_id);
    glBindTexture(GL_TEXTURE_2D, m_id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    GLint ifmt = channels == 4 ? GL_RGBA32F : channels == 3 ? GL_RGB32F : GL_R32F;
    GLenum fmt = channels == 4 ? GL_RGBA : channels == 3 ? GL_RGB : GL_RED;
    glTexImage2D(GL_TEXTURE_2D, 0, ifmt, width, height, 0, fmt, GL_FLOAT, data);
    GLint filter = linear ? GL_LINEAR : GL_NEAREST;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, repeat_s ? GL_REPEAT : GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

GlTexture::GlTexture(int face_size, const std::vector<const float*>& faces) : m_target(GL_TEXTURE_CUBE_MAP) {
    glGenTextures(1, &m_id);
    glBindTexture(GL_TEXTURE_CUBE_MAP, m_id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int f = 0; f < 6; ++f)
        glTexImage2D(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), 0, GL_R32F, face_size, face_size, 0, GL_RED, GL_FLOAT,
                     faces[size_t(f)]);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
}

GlTexture::~GlTexture() {
    if (m_id) glDeleteTextures(1, &m_id);
}

void GlTexture::bind(int unit) const {
    glActiveTexture(GLenum(GL_TEXTURE0 + unit));
    glBindTexture(m_target, m_id);
}

static GLint glWrap(WrapMode w) {
    switch (w) {
        case WrapMode::ClampToEdge:
            return GL_CLAMP_TO_EDGE;
        case WrapMode::MirroredRepeat:
            return GL_MIRRORED_REPEAT;
        case WrapMode::Repeat:
            break;
    }
    return GL_REPEAT;
}

GlSrgbTexture::GlSrgbTexture(int width, int height, const unsigned char* rgba, WrapMode wrap_s, WrapMode wrap_t,
                             bool mag_nearest) {
    glGenTextures(1, &m_id);
    glBindTexture(GL_TEXTURE_2D, m_id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag_nearest ? GL_NEAREST : GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, glWrap(wrap_s));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, glWrap(wrap_t));
}

GlSrgbTexture::~GlSrgbTexture() {
    if (m_id) glDeleteTextures(1, &m_id);
}

void GlSrgbTexture::bind(int unit) const {
    glActiveTexture(GLenum(GL_TEXTURE0 + unit));
    glBindTexture(GL_TEXTURE_2D, m_id);
}

// ---------------------------------------------------------------------------------------------

void makeUvSphere(int rings, int segments, std::vector<glm::vec3>& positions, std::vector<unsigned>& indices) {
    positions.clear();
    indices.clear();
    const double pi = std::numbers::pi;
    for (int r = 0; r <= rings; ++r) {
        double theta = pi * r / rings;
        for (int s = 0; s <= segments; ++s) {
            double phi = 2.0 * pi * s / segments;
            positions.emplace_back(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                                   float(std::sin(theta) * std::sin(phi)));
        }
    }
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            unsigned a = unsigned(r * (segments + 1) + s), b = a + unsigned(segments + 1);
            indices.insert(indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
}

std::string glErrorString() {
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) return {};
    char buf[32];
    std::snprintf(buf, sizeof buf, "GL error 0x%04x", unsigned(e));
    return buf;
}

}  // namespace probe::view
