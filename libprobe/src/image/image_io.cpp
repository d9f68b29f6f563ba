// SPDX-License-Identifier: Apache-2.0
// image_io: reader dispatch by magic bytes, and atomic outputs (temporary beside the target,
// renamed on success, removed on failure; the scheme of OIIO's maketexture.cpp), with the rules
// for standard output, streams, links and inputs of docs/reliability.md#outputs.
#include <probe/image_io.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "image/exr_io.h"
#include "image/hdr_reader.h"
#include "image/oiio_loader.h"

namespace probe {

namespace detail {

std::string temporaryPathFor(const std::string& target) {
    // A per-process generator seeded from the OS; the name only has to be unlikely to clash
    // (the temporary is created with O_EXCL).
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

// ---------------------------------------------------------------------------------------------
// Live temporaries, for removeOutputTemporaries() from a signal handler: a fixed table of names
// with an atomic state per slot (0 free, 1 being filled, 2 live), so that the handler only reads
// memory that is never freed (docs/reliability.md#outputs).

constexpr size_t kTempSlots = 1024;
constexpr size_t kTempNameMax = 4096;
std::atomic<int> g_temp_state[kTempSlots];
char g_temp_names[kTempSlots][kTempNameMax];

void registerTemporary(const std::string& path) {
    if (path.size() >= kTempNameMax) return;
    for (size_t i = 0; i < kTempSlots; ++i) {
        int expected = 0;
        if (!g_temp_state[i].compare_exchange_strong(expected, 1)) continue;
        std::memcpy(g_temp_names[i], path.c_str(), path.size() + 1);
        g_temp_state[i].store(2);
        return;
    }
}

void forgetTemporary(const std::string& path) {
    for (size_t i = 0; i < kTempSlots; ++i) {
        int expected = 2;
        if (g_temp_state[i].load() != 2 || path != g_temp_names[i]) continue;
        if (g_temp_state[i].compare_exchange_strong(expected, 1)) {
            g_temp_state[i].store(0);
            return;
        }
    }
}

void removeTemporary(const std::string& path) {
    ::unlink(path.c_str());
    forgetTemporary(path);
}

Error outputError(const std::string& target, int err) {
    return makeError(ErrorCode::OutputFailed, std::string("cannot write: ") + std::strerror(err), target);
}

// Creates a fresh temporary `<base>.<random>.tmp` (O_EXCL), so that the errno of a missing or
// read-only directory is reported as such. Returns the open descriptor, or -1 with errno set.
int createTemporary(const std::string& base, std::string& tmp) {
    for (int attempt = 0; attempt < 16; ++attempt) {
        tmp = detail::temporaryPathFor(base);
        // Registered before it exists: a signal between open() and registration would otherwise
        // leave the file behind.
        registerTemporary(tmp);
        int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) return fd;
        const int err = errno;
        forgetTemporary(tmp);
        errno = err;
        if (err != EEXIST) return -1;
    }
    return -1;
}

// The private temporary of a stream target: in $TMPDIR (or /tmp), never beside a device.
int createPrivateTemporary(std::string& tmp) {
    const char* dir = std::getenv("TMPDIR");
    return createTemporary(std::string(dir && *dir ? dir : "/tmp") + "/probe-output", tmp);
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

std::string parentDir(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

const char* streamKind(mode_t m) {
    if (S_ISCHR(m)) return "a character device";
    if (S_ISFIFO(m)) return "a pipe";
    if (S_ISSOCK(m)) return "a socket";
    if (S_ISBLK(m)) return "a block device";
    return "not a regular file";
}

}  // namespace

namespace detail {

// Where an output goes (docs/reliability.md#outputs): "-" is standard output; a symbolic link is
// followed to the file it names (which is replaced, the link kept); a character device, FIFO or
// socket is a stream, written directly; a directory or block device is refused.
Result<OutputTarget> resolveOutputTarget(const std::string& requested) {
    OutputTarget t{requested, requested, OutputKind::Regular};
    if (requested == "-") {
        t.kind = OutputKind::Stdout;
        return t;
    }
    if (requested.empty()) return makeError(ErrorCode::InvalidArgument, "empty output name");
    for (int hop = 0; hop < 40; ++hop) {
        struct stat st {};
        if (::lstat(t.resolved.c_str(), &st) != 0) {
            if (errno == ENOENT) return t;  // a new file (or the missing target of a link)
            return outputError(requested, errno);
        }
        if (S_ISLNK(st.st_mode)) {
            std::string link(size_t(st.st_size > 0 ? st.st_size : 255) + 1, '\0');
            const ssize_t n = ::readlink(t.resolved.c_str(), link.data(), link.size());
            if (n < 0 || size_t(n) >= link.size()) return outputError(requested, n < 0 ? errno : ENAMETOOLONG);
            link.resize(size_t(n));
            t.resolved = link[0] == '/' || t.resolved.find('/') == std::string::npos
                             ? link
                             : t.resolved.substr(0, t.resolved.find_last_of('/') + 1) + link;
            continue;
        }
        if (S_ISDIR(st.st_mode)) return makeError(ErrorCode::OutputFailed, "is a directory", requested);
        if (S_ISBLK(st.st_mode))
            return makeError(ErrorCode::OutputFailed, "is a block device (probe writes no disks)", requested);
        if (!S_ISREG(st.st_mode)) t.kind = OutputKind::Stream;
        return t;
    }
    return makeError(ErrorCode::OutputFailed, "too many levels of symbolic links", requested);
}

}  // namespace detail

namespace {

// Copies a finished temporary into a stream target (or standard output).
Status copyToStream(const std::string& tmp, const detail::OutputTarget& t) {
    const int in = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (in < 0) return outputError(t.requested, errno);
    const int out = t.kind == detail::OutputKind::Stdout
                        ? STDOUT_FILENO
                        : ::open(t.resolved.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);  // no O_CREAT, no O_TRUNC
    if (out < 0) {
        const int err = errno;
        ::close(in);
        return outputError(t.requested, err);
    }
    std::vector<char> buf(size_t(1) << 20);
    int err = 0;
    for (;;) {
        const ssize_t n = ::read(in, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) err = errno;
        if (n <= 0) break;
        if (!writeAll(out, buf.data(), size_t(n))) {
            err = errno;
            break;
        }
    }
    ::close(in);
    if (out != STDOUT_FILENO && ::close(out) != 0 && err == 0) err = errno;
    if (err != 0) return outputError(t.requested, err);
    return {};
}

// An advisory lock on each folder that receives a renamed output, held while a set commits, so
// that the sets of concurrent runs to one folder are committed one after the other.
class FolderLocks {
public:
    explicit FolderLocks(std::vector<std::string> dirs) {
        std::sort(dirs.begin(), dirs.end());  // one order for every process: no deadlock
        dirs.erase(std::unique(dirs.begin(), dirs.end()), dirs.end());
        std::vector<std::pair<dev_t, ino_t>> locked;
        for (const std::string& d : dirs) {
            const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
            if (fd < 0) continue;
            // One folder named two ways ("shadows" and "/abs/shadows") is locked once: a second
            // flock() on another descriptor of the same folder would wait for this process itself.
            struct stat st {};
            if (::fstat(fd, &st) != 0 ||
                std::find(locked.begin(), locked.end(), std::make_pair(st.st_dev, st.st_ino)) != locked.end()) {
                ::close(fd);
                continue;
            }
            locked.emplace_back(st.st_dev, st.st_ino);
            while (::flock(fd, LOCK_EX) != 0 && errno == EINTR) {
            }
            m_fds.push_back(fd);
        }
    }
    ~FolderLocks() {
        for (int fd : m_fds) ::close(fd);  // closing releases the lock
    }
    FolderLocks(const FolderLocks&) = delete;
    FolderLocks& operator=(const FolderLocks&) = delete;

private:
    std::vector<int> m_fds;
};

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
    if (from.empty()) return s;
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

}  // namespace

void removeOutputTemporaries() noexcept {
    for (size_t i = 0; i < kTempSlots; ++i)
        if (g_temp_state[i].load() == 2) ::unlink(g_temp_names[i]);
}

Status checkRegularFile(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int err = errno;
        return makeError(
            ErrorCode::InputUnreadable,
            err == ENOENT ? std::string("no such file") : std::string("cannot open: ") + std::strerror(err), path);
    }
    if (S_ISDIR(st.st_mode)) return makeError(ErrorCode::InputUnreadable, "is a directory", path);
    if (!S_ISREG(st.st_mode))
        return makeError(ErrorCode::InputUnreadable,
                         std::string("not seekable: ") + streamKind(st.st_mode) +
                             ", and this reader needs a regular file (save the stream to a file first)",
                         path);
    return {};
}

Status writeExrAtomic(const std::string& path, const ExrImage& image, const std::vector<std::string>& inputs) {
    AtomicFileSet set;
    set.setInputs(inputs);
    if (Status st = set.addExr(path, image); !st) return st;
    return set.commit();
}

Status writeTextAtomic(const std::string& path, const std::string& text, const std::vector<std::string>& inputs) {
    AtomicFileSet set;
    set.setInputs(inputs);
    if (Status st = set.addText(path, text); !st) return st;
    return set.commit();
}

AtomicFileSet::~AtomicFileSet() {
    if (m_committed) return;
    for (const auto& f : m_files) removeTemporary(f.tmp);
}

void AtomicFileSet::setInputs(const std::vector<std::string>& inputs) {
    for (const std::string& in : inputs) {
        struct stat st {};
        if (in != "-" && ::stat(in.c_str(), &st) == 0)
            m_inputs.push_back({in, uint64_t(st.st_dev), uint64_t(st.st_ino)});
    }
}

Status AtomicFileSet::check(const detail::OutputTarget& t) const {
    for (const Entry& e : m_files)
        if (t.kind != detail::OutputKind::Stream && e.target.kind == t.kind && e.target.resolved == t.resolved)
            return makeError(ErrorCode::InvalidArgument, "is written twice by this run (give each output its own name)",
                             t.requested);
    struct stat st {};
    if (t.kind == detail::OutputKind::Stdout || ::stat(t.resolved.c_str(), &st) != 0) return {};
    for (const Input& in : m_inputs)
        if (uint64_t(st.st_dev) == in.dev && uint64_t(st.st_ino) == in.ino)
            return makeError(ErrorCode::InvalidArgument,
                             "is the same file as the input '" + in.path + "' (writing it would destroy the input)",
                             t.requested);
    return {};
}

std::string AtomicFileSet::add(const std::string& target) {
    Result<detail::OutputTarget> t = detail::resolveOutputTarget(target);
    Status st = t ? check(*t) : Status(t.error());
    std::string tmp;
    int fd = -1;
    if (st && t->kind == detail::OutputKind::Regular) {
        fd = createTemporary(t->resolved, tmp);
        if (fd < 0) st = outputError(target, errno);
    }
    if (fd < 0) fd = createPrivateTemporary(tmp);  // a stream, or a target already refused
    if (fd >= 0) ::close(fd);                      // the writer reopens it by name
    if (!st && !m_error) m_error = st.error();
    m_files.push_back({tmp, t ? *t : detail::OutputTarget{target, target, detail::OutputKind::Regular}});
    return tmp;
}

Status AtomicFileSet::addText(const std::string& target, const std::string& text) {
    const std::string tmp = add(target);
    if (m_error) return *m_error;
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) return outputError(target, errno);
    bool ok = writeAll(fd, text.data(), text.size());
    int err = errno;
    if (::close(fd) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) return outputError(target, err);
    return {};
}

Status AtomicFileSet::addExr(const std::string& target, const ExrImage& image) {
    const std::string tmp = add(target);
    if (m_error) return *m_error;
    Status st = writeExr(tmp, image);
    if (st) return {};
    Error e = st.error();  // errors name the target, never the temporary
    e.message = replaceAll(e.message, tmp, target);
    e.path = target;
    return e;
}

Status AtomicFileSet::commit() {
    m_committed = true;
    auto removeAll = [&](size_t from) {
        for (size_t j = from; j < m_files.size(); ++j) removeTemporary(m_files[j].tmp);
    };
    if (m_error) {
        removeAll(0);
        return *m_error;
    }
    std::vector<std::string> dirs;
    for (const Entry& e : m_files)
        if (e.target.kind == detail::OutputKind::Regular) dirs.push_back(parentDir(e.target.resolved));
    FolderLocks locks(std::move(dirs));
    // Streams first: they are the outputs that can still fail (a full device, a closed pipe), and
    // a failure there must leave the regular outputs untouched.
    for (const Entry& e : m_files) {
        if (e.target.kind == detail::OutputKind::Regular) continue;
        if (Status st = copyToStream(e.tmp, e.target); !st) {
            removeAll(0);
            return st;
        }
    }
    for (size_t i = 0; i < m_files.size(); ++i) {
        const Entry& e = m_files[i];
        if (e.target.kind != detail::OutputKind::Regular) {
            removeTemporary(e.tmp);
            continue;
        }
        if (std::rename(e.tmp.c_str(), e.target.resolved.c_str()) != 0) {
            const int err = errno;
            // Outputs already renamed stay (they are complete files); the rest are removed.
            removeAll(i);
            return outputError(e.target.requested, err);
        }
        forgetTemporary(e.tmp);
    }
    return {};
}

Result<std::unique_ptr<ImageReader>> openImage(const std::string& path, const ReadOptions& opt) {
    // Dispatch on the first bytes, never on the name: a text file called x.exr must get a clear
    // error, and a .hdr renamed .png still reads.
    if (opt.max_pixels <= 0) return makeError(ErrorCode::InvalidArgument, "the pixel limit must be positive", path);
    // The readers open the file more than once (magic bytes, then the decoder) and OpenEXR seeks:
    // a pipe or device is refused with "not seekable" rather than read as a corrupt file.
    if (Status st = checkRegularFile(path); !st) return st.error();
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

namespace probe {

Result<std::vector<uint8_t>> encodePng(int width, int height, int channels, int bits, const void* pixels) {
    return detail::encodeOiioPng(width, height, channels, bits, pixels);
}

}  // namespace probe
