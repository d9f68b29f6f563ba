// SPDX-License-Identifier: Apache-2.0
// The EXR side of image_io in libprobe: argument checks, and the loader of the OpenEXR plugin
// `probe_exr` (exr_plugin.cpp), dlopen()ed the first time an EXR is read or written. libprobe
// itself never links OpenEXR (docs/image_io.md, docs/build.md).
#include "image/exr_io.h"

#include <cstdint>
#include <cstdio>
#include <string>

#include "image/exr_plugin.h"
#include "core/plugin_loader.h"

namespace probe {

namespace detail {

namespace {

using ExrPlugin = CppPlugin<ExrApi>;

CppPluginLoader<ExrApi> g_exr(kExrPluginName, "probe_exr_abi_version", "probe_exr_api", PROBE_EXR_ABI_VERSION,
                              "probe_exr");

const ExrPlugin& exrPlugin() { return g_exr.get(); }

Error notBuilt(const char* what, const std::string& path) {
    return makeError(ErrorCode::NotBuilt,
                     std::string(what) + " needs the probe_exr plugin (OpenEXR), which was not found (" +
                         exrPlugin().failure + "; set PROBE_PLUGIN_PATH)",
                     path);
}

Status validateExrImage(const ExrImage& image) {
    if (image.width <= 0 || image.height <= 0)
        return makeError(ErrorCode::InvalidArgument, "cannot write an EXR of " + std::to_string(image.width) + "x" +
                                                         std::to_string(image.height) + " pixels");
    if (image.channel_names.empty() || image.channel_names.size() != image.data.size())
        return makeError(ErrorCode::InvalidArgument, "EXR image has " + std::to_string(image.channel_names.size()) +
                                                         " channel names but " + std::to_string(image.data.size()) +
                                                         " planes");
    const size_t n = size_t(image.width) * size_t(image.height);
    for (size_t c = 0; c < image.data.size(); ++c) {
        if (image.data[c].size() != n)
            return makeError(ErrorCode::InvalidArgument, "EXR channel '" + image.channel_names[c] + "' has " +
                                                             std::to_string(image.data[c].size()) +
                                                             " values, expected " + std::to_string(n));
        if (image.channel_names[c].empty())
            return makeError(ErrorCode::InvalidArgument, "EXR channel with an empty name");
    }
    if (std::size_t(image.compression) >= kExrCompressionNames.size())
        return makeError(ErrorCode::InvalidArgument,
                         "EXR compression " + std::to_string(int(image.compression)) + " does not exist");
    if (image.threads < -1)
        return makeError(ErrorCode::InvalidArgument, "EXR threads must be -1 (as set), 0 (all cores) or more, not " +
                                                         std::to_string(image.threads));
    if (image.envmap != -1 && image.envmap != 0 && image.envmap != 1)
        return makeError(ErrorCode::InvalidArgument, "EXR envmap must be -1, 0 (latlong) or 1 (cube)");
    return {};
}

}  // namespace

const ExrApi* exrApi() { return exrPlugin().api; }

std::string exrPluginFailure() { return exrPlugin().failure; }

bool exrPluginLoaded() { return g_exr.loaded(); }

// The size of the value of an EXR attribute type that OpenEXR reads by its type (the fixed-size
// types of ImfStandardAttributes and Imath), or -1 for a type read by its size or content.
static int fixedAttributeSize(const std::string& type) {
    static constexpr struct {
        const char* type;
        int size;
    } kFixed[] = {{"box2i", 16},      {"box2f", 16},
                  {"v2i", 8},         {"v2f", 8},
                  {"v2d", 16},        {"v3i", 12},
                  {"v3f", 12},        {"v3d", 24},
                  {"m33f", 36},       {"m33d", 72},
                  {"m44f", 64},       {"m44d", 128},
                  {"int", 4},         {"float", 4},
                  {"double", 8},      {"rational", 8},
                  {"compression", 1}, {"lineOrder", 1},
                  {"envmap", 1},      {"deepImageState", 1},
                  {"tiledesc", 9},    {"chromaticities", 32},
                  {"keycode", 28},    {"timecode", 8}};
    for (const auto& f : kFixed)
        if (type == f.type) return f.size;
    return -1;
}

// The value of a chlist, preview or stringvector attribute of `size` bytes at `at` read the way
// OpenEXR reads it (ImfChannelListAttribute, ImfPreviewImageAttribute,
// ImfStringVectorAttribute): it must take exactly `size` bytes. The
// stream is left at at + size.
static Status checkContentSized(std::FILE* f, const std::string& type, int32_t size, long long at) {
    auto fail = [](const std::string& m) { return makeError(ErrorCode::InputUnreadable, m); };
    long long used = 0;
    if (type == "stringvector") {  // strings with an int length each, which OpenEXR allocates
        while (used < size) {
            unsigned char n4[4];
            if (size - used < 4 || std::fread(n4, 1, 4, f) != 4) return fail("truncated string vector");
            const int32_t n =
                int32_t(uint32_t(n4[0]) | uint32_t(n4[1]) << 8 | uint32_t(n4[2]) << 16 | uint32_t(n4[3]) << 24);
            used += 4;
            if (n < 0 || n > size - used)
                return fail("a string of " + std::to_string(n) + " bytes in " + std::to_string(size - used) + " left");
            if (std::fseek(f, n, SEEK_CUR) != 0) return fail("truncated string vector");
            used += n;
        }
    } else if (type == "preview") {
        unsigned char wh[8];
        if (size < 8 || std::fread(wh, 1, 8, f) != 8) return fail("truncated preview");
        const uint64_t w = uint32_t(wh[0]) | uint32_t(wh[1]) << 8 | uint32_t(wh[2]) << 16 | uint32_t(wh[3]) << 24;
        const uint64_t h = uint32_t(wh[4]) | uint32_t(wh[5]) << 8 | uint32_t(wh[6]) << 16 | uint32_t(wh[7]) << 24;
        if (w != 0 && h > uint64_t(size - 8) / 4 / w)  // w x h x 4 does not fit (checked without overflow)
            return fail("a " + std::to_string(w) + "x" + std::to_string(h) + " preview in " + std::to_string(size) +
                        " bytes");
        used = 8 + (long long)(w * h * 4);
    } else {
        for (;;) {  // channels: a name of at most 255 bytes and its terminator, then 16 bytes
            int c = 0, n = 0;
            while ((c = std::fgetc(f)) != 0 && c != EOF && n < 255) ++n;
            if (c == EOF) return fail("truncated channel list");
            if (c != 0) return fail("a channel name longer than 255 bytes");
            used += n + 1;
            if (n == 0) break;
            used += 16;
            if (used > size) break;  // reported below, before reading on
            if (std::fseek(f, 16, SEEK_CUR) != 0) return fail("truncated channel list");
        }
    }
    if (used > size) return fail("its content is longer than its size of " + std::to_string(size) + " bytes");
    if (used != size)
        return fail("its content takes " + std::to_string(used) + " bytes, its size says " + std::to_string(size));
    if (std::fseek(f, at + size, SEEK_SET) != 0) return fail("truncated");
    return {};
}

// Walks the EXR headers before OpenEXR reads them (docs/reliability.md#limits): OpenEXR allocates
// an attribute's value (a string, an opaque blob) and the chunk table of a part from what the
// header claims, so a 2 KB file could make it allocate gigabytes. Every attribute must fit in
// the bytes the file has, and every data window must be within max_pixels.
Status checkExrHeaders(const std::string& path, const ReadOptions& opt) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return makeError(ErrorCode::InputUnreadable, "cannot open", path);
    struct Closer {
        std::FILE* f;
        ~Closer() { std::fclose(f); }
    } closer{f};
    if (std::fseek(f, 0, SEEK_END) != 0) return makeError(ErrorCode::InputUnreadable, "not seekable", path);
    const long long file_size = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    unsigned char head[8];
    if (std::fread(head, 1, 8, f) != 8) return makeError(ErrorCode::InputUnreadable, "truncated EXR header", path);
    const uint32_t flags = uint32_t(head[5]) | uint32_t(head[6]) << 8 | uint32_t(head[7]) << 16;
    const bool multipart = (flags & 0x10u) != 0;         // bit 12 of the version field
    const size_t max_name = (flags & 0x04u) ? 255 : 31;  // bit 10: long names
    auto corrupt = [&](const std::string& what) {
        return makeError(ErrorCode::InputUnreadable, "corrupt EXR header: " + what, path);
    };
    auto readName = [&](std::string& name) -> bool {
        name.clear();
        for (int c; (c = std::fgetc(f)) != 0;) {
            if (c == EOF || name.size() >= max_name) return false;
            name += char(c);
        }
        return true;
    };
    for (int part = 0; part < 1 << 16; ++part) {
        std::string name, type;
        if (!readName(name)) return corrupt("an attribute name is unterminated or too long");
        if (name.empty()) {
            if (part == 0) return corrupt("no attributes");
            return {};  // the end of the (last) header
        }
        for (int attrs = 0; !name.empty(); ++attrs) {
            if (attrs > 1 << 16) return corrupt("too many attributes");
            if (!readName(type)) return corrupt("the type of '" + name + "' is unterminated or too long");
            unsigned char sz[4];
            if (std::fread(sz, 1, 4, f) != 4) return corrupt("truncated at '" + name + "'");
            const int32_t size =
                int32_t(uint32_t(sz[0]) | uint32_t(sz[1]) << 8 | uint32_t(sz[2]) << 16 | uint32_t(sz[3]) << 24);
            const long long at = std::ftell(f);
            if (size < 0 || size > file_size - at)
                return corrupt("attribute '" + name + "' claims " + std::to_string(size) + " bytes but the file has " +
                               std::to_string(file_size - at) + " left");
            if ((name == "dataWindow" || name == "displayWindow") && type == "box2i" && size == 16) {
                unsigned char b[16];
                if (std::fread(b, 1, 16, f) != 16) return corrupt("truncated at '" + name + "'");
                int32_t v[4];
                for (int k = 0; k < 4; ++k)
                    v[k] = int32_t(uint32_t(b[4 * k]) | uint32_t(b[4 * k + 1]) << 8 | uint32_t(b[4 * k + 2]) << 16 |
                                   uint32_t(b[4 * k + 3]) << 24);
                const long long w = (long long)v[2] - v[0] + 1, h = (long long)v[3] - v[1] + 1;
                if (name == "dataWindow" && w > 0 && h > 0 && w * h > opt.max_pixels)
                    return makeError(ErrorCode::InputInvalid,
                                     "image is " + std::to_string(w) + "x" + std::to_string(h) + " = " +
                                         std::to_string(w * h) + " pixels, more than the limit of " +
                                         std::to_string(opt.max_pixels),
                                     path, ErrorHint::MaxPixels);
            } else if (const int fixed = fixedAttributeSize(type); fixed >= 0 && size != fixed) {
                // OpenEXR reads a value of a fixed-size type by its type, whatever `size` says
                return corrupt("'" + name + "': a " + type + " of " + std::to_string(size) + " bytes (it has " +
                               std::to_string(fixed) + ")");
            } else if (type == "chlist" || type == "preview" || type == "stringvector") {
                // OpenEXR reads these by their content, not by `size`: a channel list up to its
                // empty name, a preview as width x height x 4 bytes. Content that does not end
                // where `size` says would make OpenEXR read the rest of the header from another
                // place than this walk checked (and a preview allocates what it claims).
                if (Status st = checkContentSized(f, type, size, at); !st)
                    return corrupt("'" + name + "': " + st.error().message);
            } else if (std::fseek(f, size, SEEK_CUR) != 0) {
                return corrupt("truncated at '" + name + "'");
            }
            if (!readName(name)) return corrupt("an attribute name is unterminated or too long");
        }
        if (!multipart) return {};
    }
    return corrupt("too many parts");
}

Result<std::unique_ptr<ImageReader>> openExrReader(const std::string& path, const ReadOptions& opt) {
    if (Status st = checkExrHeaders(path, opt); !st) return st.error();
    const ExrPlugin& pl = exrPlugin();
    if (!pl.api) return notBuilt("reading EXR", path);
    return pl.api->open_exr_reader(path, opt);
}

}  // namespace detail

Status writeExr(const std::string& path, const ExrImage& image) {
    if (Status v = detail::validateExrImage(image); !v) {
        Error e = v.error();
        e.path = path;
        return e;
    }
    const detail::ExrPlugin& pl = detail::exrPlugin();
    if (!pl.api) return detail::notBuilt("writing EXR", path);
    return pl.api->write_exr(path, image);
}

}  // namespace probe
