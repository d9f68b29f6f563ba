// SPDX-License-Identifier: Apache-2.0
// probe_oiio: the OpenImageIO-backed reader for every format that is not EXR, .hdr or PFM, and
// the PNG encoder (docs/specular.md#gltf-ext_lights_image_based), built as a MODULE and dlopen()ed by oiio_loader.cpp
// on first use. It exports only the C ABI of oiio_loader.h; every OIIO failure or exception becomes an error string.
#include "image/oiio_loader.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

namespace {

struct Handle {
    std::unique_ptr<OIIO::ImageInput> in;
    OIIO::ImageSpec spec;
    std::vector<float> buf;
    int band_y0 = -1, band_y1 = -1;  // rows held in buf (tiled images)
};

void setError(char* err, size_t err_size, const std::string& msg) {
    if (!err || err_size == 0) return;
    std::string m = msg;
    for (char& c : m)
        if (c == '\n' || c == '\r') c = ' ';
    while (!m.empty() && m.back() == ' ') m.pop_back();
    std::snprintf(err, err_size, "%s", m.c_str());
}

void copyString(char* dst, size_t n, const std::string& s) { std::snprintf(dst, n, "%s", s.c_str()); }

bool isIntegerType(OIIO::TypeDesc t) {
    return t.basetype != OIIO::TypeDesc::FLOAT && t.basetype != OIIO::TypeDesc::HALF &&
           t.basetype != OIIO::TypeDesc::DOUBLE;
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int probe_oiio_abi_version(void) { return PROBE_OIIO_ABI_VERSION; }

__attribute__((visibility("default"))) void* probe_oiio_open(const char* path, ProbeOiioInfo* info, char* err,
                                                             size_t err_size) {
    try {
        auto h = std::make_unique<Handle>();
        h->in = OIIO::ImageInput::open(path);
        if (!h->in) {
            setError(err, err_size, OIIO::geterror());
            return nullptr;
        }
        h->spec = h->in->spec();
        const OIIO::ImageSpec& s = h->spec;
        if (s.depth > 1) {
            setError(err, err_size, "volume images are not supported");
            return nullptr;
        }
        std::memset(info, 0, sizeof(*info));
        info->width = s.width;
        info->height = s.height;
        info->file_channels = s.nchannels;
        info->ldr = isIntegerType(s.format) ? 1 : 0;
        copyString(info->format, sizeof(info->format), h->in->format_name());
        const std::string tf = s.get_string_attribute("textureformat");
        copyString(info->textureformat, sizeof(info->textureformat), tf);
        info->dds_cubemap = (std::strcmp(h->in->format_name(), "dds") == 0 && tf == "CubeFace Environment") ? 1 : 0;
        return h.release();
    } catch (const std::exception& e) {
        setError(err, err_size, std::string("OpenImageIO failed: ") + e.what());
    } catch (...) {
        setError(err, err_size, "OpenImageIO failed");
    }
    return nullptr;
}

__attribute__((visibility("default"))) int probe_oiio_read_rows(void* handle, int y0, int count, float* out, char* err,
                                                                size_t err_size) {
    try {
        auto* h = static_cast<Handle*>(handle);
        const OIIO::ImageSpec& s = h->spec;
        const int nch = std::min(s.nchannels, 3);
        const size_t w = size_t(s.width);
        // Read the first min(3, n) channels as float (OIIO maps integers to [0, 1]) into a
        // chunk buffer, then expand to RGB: 1 or 2 channels are grey (+ alpha).
        float* src = nullptr;
        if (s.tile_width > 0 && s.tile_height > 0) {
            // Tiled (e.g. DDS cube maps: one 256x256 tile per face). read_scanlines divides by
            // the tile depth, which OIIO's DDS reader leaves at 0, so read whole tile rows and
            // keep the last band for the next chunk: memory O(tile height * width).
            const int th = s.tile_height;
            const int band0 = (y0 / th) * th;
            const int band1 = std::min(s.height, ((y0 + count + th - 1) / th) * th);
            if (!(h->band_y0 <= y0 && y0 + count <= h->band_y1)) {
                h->buf.resize(w * size_t(band1 - band0) * size_t(nch));
                if (!h->in->read_tiles(0, 0, s.x, s.x + s.width, s.y + band0, s.y + band1, s.z,
                                       s.z + std::max(1, s.depth), 0, nch, OIIO::TypeDesc::FLOAT, h->buf.data())) {
                    h->band_y0 = h->band_y1 = -1;
                    setError(err, err_size, h->in->geterror());
                    return 1;
                }
                h->band_y0 = band0;
                h->band_y1 = band1;
            }
            src = h->buf.data() + size_t(y0 - h->band_y0) * w * size_t(nch);
        } else {
            h->buf.resize(w * size_t(count) * size_t(nch));
            if (!h->in->read_scanlines(0, 0, s.y + y0, s.y + y0 + count, s.z, 0, nch, OIIO::TypeDesc::FLOAT,
                                       h->buf.data())) {
                setError(err, err_size, h->in->geterror());
                return 1;
            }
            src = h->buf.data();
        }
        const size_t n = w * size_t(count);
        if (nch == 3) {
            std::memcpy(out, src, n * 3 * sizeof(float));
        } else {
            for (size_t i = 0; i < n; ++i) {
                const float v = src[i * size_t(nch)];
                out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = v;
            }
        }
        return 0;
    } catch (const std::exception& e) {
        setError(err, err_size, std::string("OpenImageIO failed: ") + e.what());
    } catch (...) {
        setError(err, err_size, "OpenImageIO failed");
    }
    return 1;
}

__attribute__((visibility("default"))) void probe_oiio_close(void* handle) {
    try {
        auto* h = static_cast<Handle*>(handle);
        if (h && h->in) h->in->close();
        delete h;
    } catch (...) {
    }
}

__attribute__((visibility("default"))) void* probe_oiio_encode_png(int width, int height, int channels, int bits,
                                                                   const void* pixels, size_t* size, char* err,
                                                                   size_t err_size) {
    try {
        OIIO::Filesystem::IOVecOutput vec;
        auto out = OIIO::ImageOutput::create("png");
        if (!out || !out->supports("ioproxy")) {
            setError(err, err_size, out ? "the PNG writer cannot write to memory" : OIIO::geterror());
            return nullptr;
        }
        const OIIO::TypeDesc type = bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
        OIIO::ImageSpec spec(width, height, channels, type);
        // The values are stored as given (RGBD and lookup tables are codes, not colours):
        // no premultiplication of alpha and no colour-space tag.
        spec.attribute("oiio:UnassociatedAlpha", 1);
        spec.attribute("png:compressionLevel", 6);
        OIIO::Filesystem::IOProxy* proxy = &vec;
        spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
        if (!out->open("memory.png", spec) || !out->write_image(type, pixels) || !out->close()) {
            setError(err, err_size, out->geterror());
            return nullptr;
        }
        void* buf = std::malloc(vec.buffer().size());
        if (!buf) {
            setError(err, err_size, "out of memory");
            return nullptr;
        }
        std::memcpy(buf, vec.buffer().data(), vec.buffer().size());
        *size = vec.buffer().size();
        return buf;
    } catch (const std::exception& e) {
        setError(err, err_size, std::string("OpenImageIO failed: ") + e.what());
    } catch (...) {
        setError(err, err_size, "OpenImageIO failed");
    }
    return nullptr;
}

}  // extern "C"
