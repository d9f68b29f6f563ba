// SPDX-License-Identifier: Apache-2.0
// image_io: reader dispatch by magic bytes, and atomic outputs (temporary beside the target,
// renamed on success, removed on failure; the scheme of OIIO's maketexture.cpp).
#include <probe/image_io.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "image/exr_io.h"
#include "image/hdr_reader.h"
#include "image/oiio_loader.h"

namespace probe {

namespace detail {

std::string temporaryPathFor(const std::string& target) {
    // A per-process generator seeded from the OS; the name only has to be unlikely to clash
    // (the temporary is created with O_EXCL where we create it ourselves).
    static thread_local std::mt19937_64 rng{std::random_device{}() ^ (uint64_t(::getpid()) << 32)};
    static const char kHex[] = "0123456789abcdef";
    std::string suffix(12, '0');
    // The pid is mixed into every draw: a forked child inherits the generator's state.
    uint64_t r = rng() ^ (uint64_t(::getpid()) * 0x9E3779B97F4A7C15ull);
    for (char& ch : suffix) {
        ch = kHex[r & 15];
        r >>= 4;
    }
    return target + "." + suffix + ".tmp";
}

}  // namespace detail

namespace {

Error outputError(const std::string& target, int err) {
    return makeError(ErrorCode::OutputFailed, std::string("cannot write: ") + std::strerror(err), target);
}

// Creates a fresh temporary beside `target` (O_EXCL), so that the errno of a missing or
// read-only directory is reported as such. Returns the open descriptor, or -1 with errno set.
int createTemporary(const std::string& target, std::string& tmp) {
    for (int attempt = 0; attempt < 16; ++attempt) {
        tmp = detail::temporaryPathFor(target);
        int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    return -1;
}

bool writeAll(int fd, const char* data, size_t size) {
    while (size > 0) {
        ssize_t n = ::write(fd, data, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        data += n;
        size -= size_t(n);
    }
    return true;
}

Status renameOver(const std::string& tmp, const std::string& target) {
    if (std::rename(tmp.c_str(), target.c_str()) != 0) {
        int err = errno;
        std::remove(tmp.c_str());
        return outputError(target, err);
    }
    return {};
}

}  // namespace

Status writeExrAtomic(const std::string& path, const ExrImage& image) {
    std::string tmp;
    int fd = createTemporary(path, tmp);
    if (fd < 0) return outputError(path, errno);
    ::close(fd);  // OpenEXR reopens it by name
    Status st = writeExr(tmp, image);
    if (!st) {
        std::remove(tmp.c_str());
        Error e = st.error();
        e.path = path;
        return e;
    }
    return renameOver(tmp, path);
}

Status writeTextAtomic(const std::string& path, const std::string& text) {
    std::string tmp;
    int fd = createTemporary(path, tmp);
    if (fd < 0) return outputError(path, errno);
    bool ok = writeAll(fd, text.data(), text.size());
    int err = errno;
    if (::close(fd) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) {
        std::remove(tmp.c_str());
        return outputError(path, err);
    }
    return renameOver(tmp, path);
}

AtomicFileSet::~AtomicFileSet() {
    if (m_committed) return;
    for (const auto& f : m_files) std::remove(f.first.c_str());
}

std::string AtomicFileSet::add(const std::string& target) {
    std::string tmp = detail::temporaryPathFor(target);
    m_files.emplace_back(tmp, target);
    return tmp;
}

Status AtomicFileSet::commit() {
    for (size_t i = 0; i < m_files.size(); ++i) {
        const auto& [tmp, target] = m_files[i];
        if (std::rename(tmp.c_str(), target.c_str()) != 0) {
            int err = errno;
            // Outputs already renamed stay (they are complete files); the rest are removed.
            for (size_t j = i; j < m_files.size(); ++j) std::remove(m_files[j].first.c_str());
            m_committed = true;
            return outputError(target, err);
        }
    }
    m_committed = true;
    return {};
}

Result<std::unique_ptr<ImageReader>> openImage(const std::string& path, const ReadOptions& opt) {
    // Dispatch on the first bytes, never on the name: a text file called x.exr must get a clear
    // error, and a .hdr renamed .png still reads.
    if (opt.max_pixels <= 0) return makeError(ErrorCode::InvalidArgument, "the pixel limit must be positive", path);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int err = errno;
        return makeError(
            ErrorCode::InputUnreadable,
            err == ENOENT ? std::string("no such file") : std::string("cannot open: ") + std::strerror(err), path);
    }
    if (S_ISDIR(st.st_mode)) return makeError(ErrorCode::InputUnreadable, "is a directory, not an image", path);
    unsigned char magic[16] = {};
    size_t got = 0;
    {
        FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) return makeError(ErrorCode::InputUnreadable, std::string("cannot open: ") + std::strerror(errno), path);
        got = std::fread(magic, 1, sizeof(magic), f);
        const bool read_error = std::ferror(f) != 0;
        const int err = errno;
        std::fclose(f);
        if (read_error)
            return makeError(ErrorCode::InputUnreadable, std::string("cannot read: ") + std::strerror(err), path);
    }
    if (got == 0) return makeError(ErrorCode::InputUnreadable, "file is empty", path);

    auto startsWith = [&](const char* s) {
        const size_t n = std::strlen(s);
        return got >= n && std::memcmp(magic, s, n) == 0;
    };
    if (got >= 4 && std::memcmp(magic, detail::kExrMagic, 4) == 0) return detail::openExrReader(path, opt);
    if (startsWith("#?RADIANCE") || startsWith("#?RGBE")) return detail::openHdrReader(path, opt);
    // PFM: "PF" or "Pf" followed by whitespace (a bare "PF" prefix could start a text file).
    if (got >= 3 && magic[0] == 'P' && (magic[1] == 'F' || magic[1] == 'f') &&
        (magic[2] == '\n' || magic[2] == '\r' || magic[2] == ' ' || magic[2] == '\t'))
        return detail::openPfmReader(path, opt);
    return detail::openOiioReader(path, opt);
}

Result<Image> readImage(const std::string& path, const ReadOptions& opt) {
    auto reader = openImage(path, opt);
    if (!reader) return reader.error();
    Image img;
    img.info = (*reader)->info();
    img.width = img.info.width;
    img.height = img.info.height;
    // Grow the buffer chunk by chunk: a truncated file that claims huge dimensions fails after
    // its first chunk instead of after a max_pixels-sized allocation.
    const size_t row_floats = size_t(img.width) * 3;
    const int chunk = int(std::max<size_t>(1, (size_t(16) << 20) / (row_floats * sizeof(float))));
    for (int y = 0; y < img.height; y += chunk) {
        const int n = std::min(chunk, img.height - y);
        img.rgb.resize(size_t(y + n) * row_floats);
        if (Status st = (*reader)->readRows(y, n, img.rgb.data() + size_t(y) * row_floats); !st) return st.error();
    }
    return img;
}

}  // namespace probe
