// SPDX-License-Identifier: Apache-2.0
// OpenEXR writer and streaming reader. Every OpenEXR/Iex exception is caught here and turned
// into a probe::Error; none crosses the libprobe API.
#include "exr_io.h"

#include <cstring>
#include <exception>
#include <string>

#include <ImathMatrix.h>
#include <ImfAttribute.h>
#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMatrixAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include <glm/gtc/type_ptr.hpp>

namespace probe {

namespace {

Status validateExrImage(const ExrImage& image) {
    if (image.width <= 0 || image.height <= 0)
        return makeError(ErrorCode::InvalidArgument, "cannot write an EXR of " +
                         std::to_string(image.width) + "x" + std::to_string(image.height) + " pixels");
    if (image.channel_names.empty() || image.channel_names.size() != image.data.size())
        return makeError(ErrorCode::InvalidArgument,
                         "EXR image has " + std::to_string(image.channel_names.size()) +
                         " channel names but " + std::to_string(image.data.size()) + " planes");
    const size_t n = size_t(image.width) * size_t(image.height);
    for (size_t c = 0; c < image.data.size(); ++c) {
        if (image.data[c].size() != n)
            return makeError(ErrorCode::InvalidArgument,
                             "EXR channel '" + image.channel_names[c] + "' has " +
                             std::to_string(image.data[c].size()) + " values, expected " + std::to_string(n));
        if (image.channel_names[c].empty())
            return makeError(ErrorCode::InvalidArgument, "EXR channel with an empty name");
    }
    if (image.envmap != -1 && image.envmap != 0 && image.envmap != 1)
        return makeError(ErrorCode::InvalidArgument, "EXR envmap must be -1, 0 (latlong) or 1 (cube)");
    return {};
}

}  // namespace

Status writeExr(const std::string& path, const ExrImage& image) {
    if (Status v = validateExrImage(image); !v) {
        Error e = v.error();
        e.path = path;
        return e;
    }
    try {
        Imf::Header header(image.width, image.height);
        header.compression() = image.zip_compression ? Imf::ZIP_COMPRESSION : Imf::NO_COMPRESSION;
        for (const auto& [name, value] : image.string_attributes)
            header.insert(name, Imf::StringAttribute(value));
        for (const auto& [name, value] : image.float_attributes)
            header.insert(name, Imf::FloatAttribute(value));
        for (const auto& [name, value] : image.m44f_attributes) {
            // glm is column-major and Imath uses row vectors (v * M): the same 16 floats in the
            // same order are the same transform (NOTES-deps.md, "EXR attributes").
            Imath::M44f m;
            std::memcpy(&m.x[0][0], glm::value_ptr(value), sizeof(float) * 16);
            header.insert(name, Imf::M44fAttribute(m));
        }
        if (image.envmap >= 0) Imf::addEnvmap(header, Imf::Envmap(image.envmap));

        Imf::FrameBuffer fb;
        for (size_t c = 0; c < image.channel_names.size(); ++c) {
            header.channels().insert(image.channel_names[c], Imf::Channel(Imf::FLOAT));
            // The data window starts at (0, 0), so the base pointer is the first pixel.
            fb.insert(image.channel_names[c],
                      Imf::Slice(Imf::FLOAT, (char*)image.data[c].data(), sizeof(float),
                                 sizeof(float) * size_t(image.width)));
        }
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(fb);
        file.writePixels(image.height);
    } catch (const std::exception& ex) {
        return makeError(ErrorCode::OutputFailed, std::string("cannot write: ") + ex.what(), path);
    } catch (...) {
        return makeError(ErrorCode::OutputFailed, "cannot write: unknown OpenEXR error", path);
    }
    return {};
}

namespace detail {

Result<std::unique_ptr<ImageReader>> openExrReader(const std::string& path, const ReadOptions&) {
    return makeError(ErrorCode::NotBuilt, "EXR reading is not implemented yet", path);
}

}  // namespace detail

}  // namespace probe
