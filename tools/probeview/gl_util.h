// SPDX-License-Identifier: Apache-2.0
// Small RAII helpers over GL 3.3 core objects: programs built from the embedded shaders, float
// render targets, meshes, textures, and read-back in image order (row 0 on top).
// Requires a current context (OsMesaContext). Includes <glad/gl.h>: never include it together
// with <GL/gl.h> or <GL/osmesa.h>.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glad/gl.h>
#include <glm/glm.hpp>

#include <probe/error.h>
#include <probe/scene.h>

namespace probe::view {

/// A linked program. Moves only.
class GlProgram {
public:
    GlProgram() = default;
    ~GlProgram();
    GlProgram(GlProgram&& o) noexcept : m_id(o.m_id) { o.m_id = 0; }
    GlProgram& operator=(GlProgram&& o) noexcept;
    GlProgram(const GlProgram&) = delete;
    GlProgram& operator=(const GlProgram&) = delete;

    /// Compiles and links the embedded `vert` and `frag` (with `#include` expanded, `defines`
    /// added). Errors: ErrorCode::InvalidArgument with the compiler log (a programming error).
    static Result<GlProgram> build(std::string_view vert, std::string_view frag,
                                   const std::vector<std::string>& defines = {});

    GLuint id() const { return m_id; }
    void use() const { glUseProgram(m_id); }
    GLint loc(const char* name) const { return glGetUniformLocation(m_id, name); }
    void set(const char* name, float v) const { glUniform1f(loc(name), v); }
    void set(const char* name, int v) const { glUniform1i(loc(name), v); }
    void set(const char* name, const glm::vec3& v) const { glUniform3fv(loc(name), 1, &v[0]); }
    void set(const char* name, const glm::vec4& v) const { glUniform4fv(loc(name), 1, &v[0]); }
    void set(const char* name, const glm::mat4& m) const { glUniformMatrix4fv(loc(name), 1, GL_FALSE, &m[0][0]); }

private:
    GLuint m_id = 0;
};

/// A framebuffer with float colour attachments (GL_RGBA32F, GL_R32F, ...) and a 32-bit float
/// depth buffer.
class GlTarget {
public:
    GlTarget(int width, int height, const std::vector<GLenum>& color_formats);
    ~GlTarget();
    GlTarget(const GlTarget&) = delete;
    GlTarget& operator=(const GlTarget&) = delete;

    /// Binds the framebuffer, sets the viewport, enables all attachments as draw buffers.
    void bind() const;
    /// Clears attachment i to `value` and the depth to 1.
    void clear(const std::vector<glm::vec4>& values) const;
    /// GL_FRAMEBUFFER_COMPLETE?
    bool complete() const;
    /// Reads attachment i as `channels` floats per pixel (1 or 4), row 0 = the top of the image
    /// (NDC y = +1) when top_first, else GL's bottom row first.
    std::vector<float> read(int attachment, int channels, bool top_first = true) const;

    int width() const { return m_w; }
    int height() const { return m_h; }

private:
    int m_w, m_h;
    GLuint m_fbo = 0, m_depth = 0;
    std::vector<GLuint> m_color;
};

/// A triangle mesh in a VAO: attribute 0 position (vec3), 1 normal (vec3), 2 uv (vec2).
class GlMesh {
public:
    GlMesh(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
           const std::vector<glm::vec2>& uvs, const std::vector<unsigned>& indices);
    ~GlMesh();
    GlMesh(const GlMesh&) = delete;
    GlMesh& operator=(const GlMesh&) = delete;
    void draw() const;
    /// Draws `count` indices starting at index `first`.
    void drawRange(size_t first, size_t count) const;

private:
    GLuint m_vao = 0, m_buf[4] = {0, 0, 0, 0};
    GLsizei m_count = 0;
};

/// A 2D float texture (GL_RGBA32F/GL_RGB32F/GL_R32F from `channels` = 4/3/1), rows uploaded in
/// the given order (the first row is texture coordinate t = 0).
class GlTexture {
public:
    GlTexture(int width, int height, int channels, const float* data, bool linear, bool repeat_s);
    /// A cube map from six faces (+X -X +Y -Y +Z -Z), one float channel each, rows in file order.
    GlTexture(int face_size, const std::vector<const float*>& faces);
    ~GlTexture();
    GlTexture(const GlTexture&) = delete;
    GlTexture& operator=(const GlTexture&) = delete;
    void bind(int unit) const;

private:
    GLuint m_id = 0;
    GLenum m_target = GL_TEXTURE_2D;
};

/// A base-colour texture: RGBA8 sRGB-encoded bytes uploaded as GL_SRGB8_ALPHA8 (GL decodes
/// to linear on sampling, before filtering), rows in the given order (first row = t = 0, which
/// is glTF's v = 0), mipmaps generated, LINEAR_MIPMAP_LINEAR / LINEAR filtering (NEAREST
/// magnification when `mag_nearest`), wrap modes as GL enums (REPEAT, CLAMP_TO_EDGE,
/// MIRRORED_REPEAT; anything else → REPEAT).
class GlSrgbTexture {
public:
    GlSrgbTexture(int width, int height, const unsigned char* rgba, WrapMode wrap_s, WrapMode wrap_t, bool mag_nearest);
    ~GlSrgbTexture();
    GlSrgbTexture(const GlSrgbTexture&) = delete;
    GlSrgbTexture& operator=(const GlSrgbTexture&) = delete;
    void bind(int unit) const;

private:
    GLuint m_id = 0;
};

/// A unit UV sphere (positions = normals) with `rings` x `segments` quads.
void makeUvSphere(int rings, int segments, std::vector<glm::vec3>& positions, std::vector<unsigned>& indices);

/// glGetError() as text, "" when there is none.
std::string glErrorString();

}  // namespace probe::view
