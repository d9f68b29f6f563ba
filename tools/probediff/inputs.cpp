// SPDX-License-Identifier: Apache-2.0
#include "inputs.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include <probe/image_io.h>

#include "cli_common.h"

namespace probe::diff_tool {

namespace {

// KTX 2.0 file identifier: «KTX 20»\r\n\x1A\n.
constexpr unsigned char kKtx2Magic[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

Result<std::string> firstBytes(const std::string& path, size_t n) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return makeError(ErrorCode::InputUnreadable, "is a directory", path);
    std::ifstream f(path, std::ios::binary);
    if (!f) return makeError(ErrorCode::InputUnreadable, "cannot open file", path);
    std::string s(n, '\0');
    f.read(s.data(), std::streamsize(n));
    s.resize(size_t(f.gcount()));
    if (s.empty()) return makeError(ErrorCode::InputUnreadable, "empty file", path);
    return s;
}

// shproject's SH JSON ("radiance") or shadowbake's sidecar ("lights").
Result<Input> readJson(const std::string& path) {
    Result<std::string> text = cli::readTextInput(path);
    if (!text) return text.error();
    const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
    Input in;
    in.path = path;
    if (j.is_object() && j.contains("radiance")) {
        Result<ShDocument> sh = ShDocument::parse(*text);
        if (!sh) return makeError(sh.error().code, sh.error().message, path, sh.error().hint);
        in.kind = Kind::Sh;
        in.sh = std::move(*sh);
        return in;
    }
    if (j.is_object() && j.contains("lights")) {
        Result<ShadowSidecar> s = ShadowSidecar::parse(*text);
        if (!s) return makeError(s.error().code, s.error().message, path);
        in.kind = Kind::Shadow;
        in.shadow = std::move(*s);
        return in;
    }
    if (j.is_object() && j.contains("profile"))
        return makeError(ErrorCode::Unsupported,
                         "an SH engine profile (shproject --format " + j["profile"].dump() +
                             "): compare shproject's --format json output instead",
                         path);
    if (j.is_discarded()) return makeError(ErrorCode::InputInvalid, "malformed JSON", path);
    return makeError(
        ErrorCode::InputInvalid,
        "a JSON document that is neither shproject's SH JSON (\"radiance\") nor shadowbake's sidecar (\"lights\")",
        path);
}

// Every map's Z channel, read through libprobe's EXR reader (ReadOptions::channels = "Z").
Status readShadowMaps(Input& in) {
    const std::filesystem::path dir = std::filesystem::path(in.path).parent_path();
    for (ShadowSidecarLight& l : in.shadow.lights)
        for (ShadowSidecarMap& m : l.maps) {
            const std::string file = (dir / m.file).string();
            ReadOptions ro;
            ro.channels = "Z";
            Result<Image> img = readImage(file, ro);
            if (!img) return img.error();
            if (img->width != m.width || img->height != m.height)
                return makeError(ErrorCode::InputInvalid,
                                 "map is " + std::to_string(img->width) + "x" + std::to_string(img->height) +
                                     ", the sidecar says " + std::to_string(m.width) + "x" + std::to_string(m.height),
                                 file);
            m.z.resize(img->rgb.size() / 3);
            for (size_t k = 0; k < m.z.size(); ++k) m.z[k] = img->rgb[3 * k];
        }
    return {};
}

Result<Input> readEnvironment(const std::string& path, std::vector<std::string> paths) {
    EnvInputOptions opt;
    opt.paths = std::move(paths);
    Result<EnvImage> env = readEnvironmentFile(opt);
    if (!env) {
        // a bare shadow-map EXR (Z only) gets a message that says what to compare instead
        ReadOptions z;
        z.channels = "Z";
        if (env.error().code == ErrorCode::InputInvalid && openImage(opt.paths.front(), z))
            return makeError(ErrorCode::Unsupported,
                             "a shadow-map EXR (Z only): compare shadowbake's JSON sidecars instead", path);
        return env.error();
    }
    Input in;
    in.kind = Kind::Environment;
    in.path = path;
    in.env = std::move(*env);
    return in;
}

}  // namespace

const char* kindName(Kind k) {
    switch (k) {
        case Kind::Sh:
            return "sh";
        case Kind::Environment:
            return "environment";
        case Kind::Shadow:
            return "shadow";
        case Kind::Cube:
            return "cube";
    }
    return "?";
}

Result<Input> readInput(const std::string& path) {
    if (path.find("%s") != std::string::npos) {
        Result<std::vector<std::string>> faces = cli::expandFaces(path);
        if (!faces) return makeError(ErrorCode::InvalidArgument, faces.error().message, path);
        return readEnvironment(path, *faces);
    }
    Result<std::string> head = firstBytes(path, 64);
    if (!head) return head.error();
    if (head->size() >= sizeof kKtx2Magic && std::memcmp(head->data(), kKtx2Magic, sizeof kKtx2Magic) == 0) {
        Result<KtxCube> cube = readKtx2CubeFile(path);
        if (!cube) return cube.error();
        Input in;
        in.kind = Kind::Cube;
        in.path = path;
        in.cube = std::move(*cube);
        return in;
    }
    const size_t first = head->find_first_not_of(" \t\r\n");
    if (first != std::string::npos && (*head)[first] == '{') {
        Result<Input> in = readJson(path);
        if (in && in->kind == Kind::Shadow)
            if (Status st = readShadowMaps(*in); !st) return st.error();
        return in;
    }
    return readEnvironment(path, {path});
}

}  // namespace probe::diff_tool
