// SPDX-License-Identifier: Apache-2.0
#include "scene/gltf_materials.h"

#include <algorithm>
#include <optional>

#include <stb_image.h>

namespace probe::gltf {
namespace {

using json = nlohmann::json;

WrapMode wrapMode(int gl) {
    switch (gl) {
        case 33071:
            return WrapMode::ClampToEdge;
        case 33648:
            return WrapMode::MirroredRepeat;
        default:
            return WrapMode::Repeat;
    }
}

TextureFilter textureFilter(int gl) {
    switch (gl) {
        case 9728:
            return TextureFilter::Nearest;
        case 9729:
            return TextureFilter::Linear;
        case 9984:
            return TextureFilter::NearestMipmapNearest;
        case 9985:
            return TextureFilter::LinearMipmapNearest;
        case 9986:
            return TextureFilter::NearestMipmapLinear;
        case 9987:
            return TextureFilter::LinearMipmapLinear;
        default:
            return TextureFilter::Unspecified;
    }
}

struct SamplerModes {
    WrapMode wrap_s = WrapMode::Repeat, wrap_t = WrapMode::Repeat;
    TextureFilter mag = TextureFilter::Unspecified, min = TextureFilter::Unspecified;
};

SamplerModes samplerModes(const tinygltf::Model& model, int sampler) {
    SamplerModes m;
    if (sampler < 0 || std::size_t(sampler) >= model.samplers.size()) return m;
    const tinygltf::Sampler& s = model.samplers[std::size_t(sampler)];
    m.wrap_s = wrapMode(s.wrapS);
    m.wrap_t = wrapMode(s.wrapT);
    m.mag = textureFilter(s.magFilter);
    m.min = textureFilter(s.minFilter);
    return m;
}

// Decodes each glTF image at most once, for colour and alpha alike, after checking its
// dimensions against the pixel budget (docs/shadowbake.md#scene).
class TextureDecoder {
public:
    TextureDecoder(const tinygltf::Model& model, const EncodedImages& images, const AccessorReader& reader,
                   long long budget, const std::string& path)
        : m_model(model), m_images(images), m_reader(reader), m_budget(budget), m_path(path) {}

    // The decoded image (component 4, bits 8 or 16), an InputUnreadable error when it cannot be
    // read or decoded, or InputInvalid when it does not fit the budget.
    Result<const tinygltf::Image*> decode(int index, const std::string& what) {
        if (auto it = m_decoded.find(index); it != m_decoded.end()) {
            if (!it->second) return unreadable(index, what);  // failed before
            return &*it->second;
        }
        auto r = decodeNew(index, what);
        if (!r) {
            if (r.error().code == ErrorCode::InputUnreadable) m_decoded[index] = std::nullopt;
            return r.error();
        }
        return &*(m_decoded[index] = std::move(*r));
    }

private:
    Result<std::pair<const unsigned char*, std::size_t>> encoded(int index, const std::string& what) const {
        const tinygltf::Image& img = m_model.images[std::size_t(index)];
        if (img.bufferView >= 0) {
            const std::size_t len = std::size_t(img.bufferView) < m_model.bufferViews.size()
                                        ? m_model.bufferViews[std::size_t(img.bufferView)].byteLength
                                        : 0;
            auto b = m_reader.viewBytes(img.bufferView, 0, len, "images[" + std::to_string(index) + "]");
            if (!b) return b.error();
            return std::make_pair(*b, len);
        }
        auto it = m_images.uri_bytes.find(index);
        if (it == m_images.uri_bytes.end() || it->second.empty()) return unreadable(index, what);
        return std::make_pair(it->second.data(), it->second.size());
    }

    Result<tinygltf::Image> decodeNew(int index, const std::string& what) {
        auto bytes = encoded(index, what);
        if (!bytes) return bytes.error();
        const auto [data, size] = *bytes;
        if (size > std::size_t(1) << 31) return unreadable(index, what);
        int w = 0, h = 0, comp = 0;
        if (!stbi_info_from_memory(data, int(size), &w, &h, &comp) || w <= 0 || h <= 0) return unreadable(index, what);
        const long long pixels = (long long)w * h;
        if (pixels > m_budget - m_used)
            return makeError(ErrorCode::InputInvalid,
                             "images[" + std::to_string(index) + "] is " + std::to_string(w) + "x" + std::to_string(h) +
                                 " = " + std::to_string(pixels) + " pixels; with the textures before it that is more " +
                                 "than the budget of " + std::to_string(m_budget) + " texture pixels",
                             m_path);
        m_used += pixels;
        tinygltf::Image img = m_model.images[std::size_t(index)];
        std::string err, warn;
        if (!tinygltf::LoadImageData(&img, index, &err, &warn, 0, 0, data, int(size), nullptr))
            return unreadable(index, what);
        const int bpc = img.bits == 16 ? 2 : 1;
        if (img.width <= 0 || img.height <= 0 || img.component < 1 || img.component > 4 ||
            img.image.size() < std::size_t(img.width) * std::size_t(img.height) * std::size_t(img.component * bpc))
            return unreadable(index, what);
        return img;
    }

    Error unreadable(int index, const std::string& what) const {
        return makeError(ErrorCode::InputUnreadable,
                         "images[" + std::to_string(index) + "] (" + what + ") could not be loaded or decoded", m_path);
    }

    const tinygltf::Model& m_model;
    const EncodedImages& m_images;
    const AccessorReader& m_reader;
    long long m_budget;
    long long m_used = 0;
    const std::string& m_path;
    std::map<int, std::optional<tinygltf::Image>> m_decoded;
};

ColorTexture colorTexture(const tinygltf::Image& img, const SamplerModes& sm) {
    ColorTexture ct;
    ct.width = img.width;
    ct.height = img.height;
    const std::size_t count = std::size_t(img.width) * std::size_t(img.height);
    ct.rgba.resize(count * 4);
    const int nc = img.component, bpc = img.bits == 16 ? 2 : 1;
    for (std::size_t p = 0; p < count; ++p) {
        auto ch = [&](int c) {  // high byte of 16-bit samples (little-endian)
            return img.image[(p * std::size_t(nc) + std::size_t(c)) * std::size_t(bpc) + std::size_t(bpc - 1)];
        };
        std::uint8_t* o = &ct.rgba[p * 4];
        if (nc <= 2) {
            o[0] = o[1] = o[2] = ch(0);
            o[3] = nc == 2 ? ch(1) : 255;
        } else {
            o[0] = ch(0);
            o[1] = ch(1);
            o[2] = ch(2);
            o[3] = nc == 4 ? ch(3) : 255;
        }
    }
    ct.wrap_s = sm.wrap_s;
    ct.wrap_t = sm.wrap_t;
    ct.mag_filter = sm.mag;
    ct.min_filter = sm.min;
    return ct;
}

AlphaTexture alphaTexture(const tinygltf::Image& img, const SamplerModes& sm) {
    AlphaTexture at;
    at.width = img.width;
    at.height = img.height;
    at.alpha.resize(std::size_t(img.width) * std::size_t(img.height), 1.0f);
    const int bpc = img.bits == 16 ? 2 : 1;
    if (img.component == 4 || img.component == 2) {
        const int ac = img.component - 1;
        for (std::size_t p = 0; p < at.alpha.size(); ++p) {
            const unsigned char* px =
                img.image.data() + (p * std::size_t(img.component) + std::size_t(ac)) * std::size_t(bpc);
            at.alpha[p] = bpc == 2 ? float((px[0] | (px[1] << 8)) / 65535.0) : float(px[0] / 255.0);
        }
    }
    at.wrap_s = sm.wrap_s;
    at.wrap_t = sm.wrap_t;
    at.mag_filter = sm.mag;
    return at;
}

// The plain factors of glTF material `mi` (the schema check has fixed the types and values).
SceneMaterial materialFactors(const tinygltf::Material& gm, const json& jm) {
    SceneMaterial sm;
    const std::string mode = jm.value("alphaMode", std::string("OPAQUE"));
    sm.alpha_mode = mode == "MASK" ? AlphaMode::Mask : mode == "BLEND" ? AlphaMode::Blend : AlphaMode::Opaque;
    sm.alpha_cutoff = jm.value("alphaCutoff", 0.5);
    sm.double_sided = jm.value("doubleSided", false);
    const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) {
        sm.base_alpha = f[3];
        sm.base_color = glm::dvec4(f[0], f[1], f[2], f[3]);
    }
    sm.metallic = gm.pbrMetallicRoughness.metallicFactor;
    sm.roughness = gm.pbrMetallicRoughness.roughnessFactor;
    sm.tex_coord = std::max(0, gm.pbrMetallicRoughness.baseColorTexture.texCoord);
    return sm;
}

class MaterialCollector {
public:
    MaterialCollector(const tinygltf::Model& model, TextureDecoder& decoder, const GltfLoadOptions& options,
                      Scene& scene)
        : m_model(model), m_decoder(decoder), m_options(options), m_scene(scene) {}

    // The base-colour image for renderers (every alpha mode). An image that cannot be decoded
    // leaves -1: shadow geometry does not depend on it. The pixel budget is an error.
    Result<int> colorSlot(int tex) {
        if (auto it = m_color.find(tex); it != m_color.end()) return it->second;
        const tinygltf::Texture& gt = m_model.textures[std::size_t(tex)];
        int slot = -1;
        if (gt.source >= 0) {
            auto img = m_decoder.decode(gt.source, "the base colour of textures[" + std::to_string(tex) + "]");
            if (!img && img.error().code != ErrorCode::InputUnreadable) return img.error();
            if (img) {
                slot = int(m_scene.color_textures.size());
                m_scene.color_textures.push_back(colorTexture(**img, samplerModes(m_model, gt.sampler)));
            }
        }
        m_color[tex] = slot;
        return slot;
    }

    // The alpha of a MASK material's base-colour texture: decides coverage, so every failure
    // is an error.
    Result<int> alphaSlot(int tex, std::size_t mi) {
        if (auto it = m_alpha.find(tex); it != m_alpha.end()) return it->second;
        const tinygltf::Texture& gt = m_model.textures[std::size_t(tex)];
        if (gt.source < 0)
            return makeError(ErrorCode::InputInvalid, "textures[" + std::to_string(tex) + "] has no image source",
                             m_scene.path);
        auto img = m_decoder.decode(gt.source, "the alpha mask of materials[" + std::to_string(mi) + "]");
        if (!img) return img.error();
        const int slot = int(m_scene.textures.size());
        m_scene.textures.push_back(alphaTexture(**img, samplerModes(m_model, gt.sampler)));
        m_alpha[tex] = slot;
        return slot;
    }

    Status material(const tinygltf::Material& gm, const json& jm, std::size_t mi) {
        SceneMaterial sm = materialFactors(gm, jm);
        const int tex = gm.pbrMetallicRoughness.baseColorTexture.index;
        if (tex >= 0 && m_options.color_textures) {
            auto slot = colorSlot(tex);
            if (!slot) return slot.error();
            sm.color_texture = *slot;
        }
        if (sm.alpha_mode == AlphaMode::Mask && tex >= 0) {
            auto slot = alphaSlot(tex, mi);
            if (!slot) return slot.error();
            sm.texture = *slot;
        }
        m_scene.materials.push_back(sm);
        return {};
    }

private:
    const tinygltf::Model& m_model;
    TextureDecoder& m_decoder;
    const GltfLoadOptions& m_options;
    Scene& m_scene;
    std::map<int, int> m_color, m_alpha;  // glTF texture -> slot
};

}  // namespace

bool keepImageBytes(tinygltf::Image* image, int image_idx, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void* user) {
    // Images in buffer views are read from the (bound-checked) view when they are decoded.
    if (image->bufferView < 0 && bytes && size > 0)
        static_cast<EncodedImages*>(user)->uri_bytes[image_idx].assign(bytes, bytes + size);
    return true;
}

Status collectMaterials(const tinygltf::Model& model, const json& doc, const EncodedImages& images,
                        const AccessorReader& reader, const GltfLoadOptions& options, Scene& scene) {
    TextureDecoder decoder(model, images, reader, options.max_texture_pixels, scene.path);
    MaterialCollector collector(model, decoder, options, scene);
    scene.materials.push_back(SceneMaterial{});
    for (std::size_t mi = 0; mi < model.materials.size(); ++mi) {
        Status s = collector.material(model.materials[mi], doc["materials"][mi], mi);
        if (!s) return s;
    }
    return {};
}

}  // namespace probe::gltf
