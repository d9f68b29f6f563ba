// SPDX-License-Identifier: Apache-2.0
#include "cli_common.h"
#include "completion.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <clocale>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <locale>
#include <new>
#include <set>
#include <vector>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <probe/image_io.h>

#include <nlohmann/json.hpp>

namespace probe::cli {

namespace {

// Length of the valid UTF-8 sequence that starts at s[i] (1 to 4), or 0 when the bytes there are
// not valid UTF-8 (overlong forms, surrogates and values above U+10FFFF included).
size_t utf8Length(std::string_view s, size_t i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) return 1;
    size_t n = 0;
    uint32_t cp = 0;
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
        cp = c & 0x1Fu;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        cp = c & 0x0Fu;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        cp = c & 0x07u;
    } else {
        return 0;
    }
    if (i + n > s.size()) return 0;
    for (size_t k = 1; k < n; ++k) {
        const unsigned char d = static_cast<unsigned char>(s[i + k]);
        if ((d & 0xC0u) != 0x80u) return 0;
        cp = (cp << 6) | (d & 0x3Fu);
    }
    if (n == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) return 0;
    if (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) return 0;
    return n;
}

void appendHexByte(std::string& out, unsigned char b) {
    static const char kHex[] = "0123456789abcdef";
    out += "\\x";
    out += kHex[b >> 4];
    out += kHex[b & 15];
}

std::string gigabytes(double bytes) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / double(1ull << 30));
    return buf;
}

extern "C" void onTerminatingSignal(int sig) {
    probe::removeOutputTemporaries();
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}

// The width of the progress line drawn on the terminal (0: none): a message clears it first, so
// that it starts on a line of its own (docs/cli.md#progress).
std::atomic<size_t> g_bar_width{0};

void clearProgressLine() {
    if (const size_t w = g_bar_width.exchange(0); w > 0) {
        std::fprintf(stderr, "\r%*s\r", int(w), "");
        std::fflush(stderr);
    }
}

// The reporter of the running tool, for the last-resort handlers below.
std::atomic<const Reporter*> g_reporter{nullptr};

// Out of memory in any thread: no allocation from here on (a fixed buffer), temporaries removed,
// one line in the tool's error format, exit 2 (docs/reliability.md#memory).
void onOutOfMemory() {
    std::set_new_handler(nullptr);
    probe::removeOutputTemporaries();
    const Reporter* rep = g_reporter.load();
    const char* tool = rep ? rep->tool().c_str() : program_invocation_short_name;
    static const char kMessage[] =
        "out of memory: the input or the requested output is too large for the memory this process may use "
        "(docs/reliability.md#memory)";
    char buf[512];
    const int n =
        rep && rep->json()
            ? std::snprintf(buf, sizeof buf,
                            "{\"level\":\"error\",\"code\":2,\"tool\":\"%s\",\"path\":\"\",\"message\":\"%s\"}\n", tool,
                            kMessage)
            : std::snprintf(buf, sizeof buf, "%s: error: %s\n", tool, kMessage);
    if (n > 0) [[maybe_unused]]
        ssize_t w = ::write(STDERR_FILENO, buf, std::min(size_t(n), sizeof buf - 1));
    ::_exit(kExitInput);
}

// An exception nothing caught: reported as an internal error (exit 2) instead of an abort, with
// the temporaries removed.
void onTerminate() {
    probe::removeOutputTemporaries();
    std::string what = "unexpected exception";
    if (std::exception_ptr e = std::current_exception()) {
        try {
            std::rethrow_exception(e);
        } catch (const std::exception& x) {
            what = x.what();
        } catch (...) {
        }
    }
    if (const Reporter* rep = g_reporter.load())
        rep->error(kExitInput, "", "internal error: " + what);
    else
        std::fprintf(stderr, "%s: error: internal error: %s\n", program_invocation_short_name,
                     escapeText(what).c_str());
    std::cerr.flush();
    ::_exit(kExitInput);
}

}  // namespace

bool isUtf8(std::string_view s) {
    for (size_t i = 0; i < s.size();) {
        const size_t n = utf8Length(s, i);
        if (n == 0) return false;
        i += n;
    }
    return true;
}

std::string escapeText(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (size_t i = 0; i < s.size();) {
        const size_t n = utf8Length(s, i);
        const unsigned char c = static_cast<unsigned char>(s[i]);
        // C0 controls, DEL, and the C1 controls U+0080-U+009F (0xC2 0x80-0x9F) are escaped byte by byte.
        const bool control =
            (n == 1 && (c < 0x20 || c == 0x7F)) || (n == 2 && c == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0);
        if (n == 0 || control) {
            for (size_t k = 0; k < std::max<size_t>(n, 1); ++k)
                appendHexByte(out, static_cast<unsigned char>(s[i + k]));
            i += std::max<size_t>(n, 1);
        } else if (c == '\\') {
            out += "\\\\";
            ++i;
        } else {
            out.append(s.substr(i, n));
            i += n;
        }
    }
    return out;
}

void Reporter::emit(const char* level, int code, const std::string& path, const std::string& message) const {
    const std::string p = escapeText(path), m = escapeText(message);
    clearProgressLine();
    if (m_json) {
        // Every field is valid UTF-8 after escapeText(): dump() cannot throw.
        nlohmann::ordered_json j = {{"level", level}, {"code", code}, {"tool", m_tool}, {"path", p}, {"message", m}};
        std::cerr << j.dump() << std::endl;
    } else {
        std::cerr << m_tool << ": " << level << ": " << (p.empty() ? "" : p + ": ") << m << std::endl;
    }
}

std::string versionString(const std::string& tool) { return tool + " " + PROBE_VERSION; }

Reporter::Reporter(std::string tool, HintTable hints) : m_tool(std::move(tool)), m_hints(std::move(hints)) {
    g_reporter.store(this);
}

std::string Reporter::describe(const Error& e) const {
    const auto it = m_hints.find(e.hint);
    return it == m_hints.end() ? e.message : e.message + it->second;
}

Reporter::~Reporter() {
    const Reporter* self = this;
    g_reporter.compare_exchange_strong(self, nullptr);
}

int Reporter::error(int exit_code, const std::string& path, const std::string& message) const {
    emit("error", exit_code, path, message);
    return exit_code;
}

void Reporter::warning(const std::string& path, const std::string& message) const {
    if (!m_quiet) emit("warning", 0, path, message);
}

void Reporter::note(const std::string& path, const std::string& message) const {
    if (!m_quiet) emit("note", 0, path, message);
}

void initProcess() {
    std::locale::global(std::locale::classic());
    std::setlocale(LC_ALL, "C");
    std::ios::sync_with_stdio(false);
    ::signal(SIGPIPE, SIG_IGN);
    std::set_new_handler(onOutOfMemory);
    std::set_terminate(onTerminate);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction old {};
        if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;  // nohup: stay ignored
        struct sigaction sa {};
        sa.sa_handler = onTerminatingSignal;
        sigemptyset(&sa.sa_mask);
        ::sigaction(sig, &sa, nullptr);
    }
}

Status checkMemory(double bytes, const std::string& what) {
    double limit = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
    struct rlimit rl {};
    if (::getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) limit = std::min(limit, double(rl.rlim_cur));
    if (!(limit > 0) || bytes <= limit) return {};
    return makeError(ErrorCode::InvalidArgument, what + " needs about " + gigabytes(bytes) +
                                                     " of memory, more than this process may use (" + gigabytes(limit) +
                                                     ": physical memory or ulimit -v)");
}

void addCommonFlags(CLI::App& app, bool& quiet) {
    app.add_flag("-q,--quiet", quiet, "only print errors");
    app.add_flag("--json-errors")->description("errors as JSON objects on stderr, one per line");
}

namespace {

// docs/cli.md#shared-options: `Usage: TOOL`, every default shown, --version last.
void applyHelpConventions(CLI::App& app, const std::string& tool) {
    app.name(tool);
    // Flags have no default to show; a default the tool stated (->default_str) stays.
    for (CLI::Option* o : app.get_options())
        if (o->get_type_size() != 0 && o->get_default_str().empty()) o->capture_default_str();
    app.set_version_flag("--version", versionString(tool), "print the tool's name and version, and exit");
}

}  // namespace

bool parse(CLI::App& app, int argc, char** argv, Reporter& reporter, int& exit_code) {
    applyHelpConventions(app, reporter.tool());
    if (argc == 2 && std::string(argv[1]) == "--bash-completion") {  // docs/build.md#completions
        std::cout << bashCompletion(app, reporter.tool());
        exit_code = kExitOk;
        return false;
    }
    for (int i = 1; i < argc; ++i)
        if (std::string(argv[i]) == "--json-errors") reporter.setJson(true);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        exit_code = app.exit(e);
        return false;
    } catch (const CLI::CallForAllHelp& e) {
        exit_code = app.exit(e);
        return false;
    } catch (const CLI::CallForVersion& e) {
        exit_code = app.exit(e);
        return false;
    } catch (const CLI::ParseError& e) {
        std::string msg = e.what();
        for (char& c : msg)
            if (c == '\n') c = ' ';
        exit_code = reporter.error(kExitUsage, "", msg + " (see --help)");
        return false;
    }
    return true;
}

Progress::Progress(const std::string& label, bool quiet) : m_label(label) {
    m_enabled = !quiet && isatty(STDERR_FILENO);
}

Progress::~Progress() { finish(); }

namespace {

// "1:05" or "2:03:07"; "--:--" when not known yet.
std::string clockText(double seconds) {
    if (!(seconds >= 0.0) || seconds > 360000.0) return "--:--";
    const long long s = (long long)std::llround(seconds);
    char buf[32];
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%lld:%02lld", s / 60, s % 60);
    return buf;
}

}  // namespace

void Progress::update(long long done, long long total) {
    if (!m_enabled || total <= 0) return;
    done = std::clamp(done, 0LL, total);
    const auto now = std::chrono::steady_clock::now();
    if (m_start_done < 0) {  // the rate is measured from the first report: set-up work is not counted
        m_start = now;
        m_start_done = done;
    }
    if (m_drawn && done < total && now - m_last_draw < kRedraw) return;
    m_drawn = true;
    m_last_draw = now;
    const double share = double(done) / double(total);
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    // The time left at the mean rate since the first report; unknown until some work is done.
    const double eta =
        done > m_start_done && elapsed > 0.0 ? elapsed * double(total - done) / double(done - m_start_done) : -1.0;
    constexpr int kBar = 30;
    const int bar = int(share * kBar);
    char line[256];
    const int n =
        std::snprintf(line, sizeof line, "\r%s [%.*s%*s] %5.1f%%  ETA %s ", m_label.c_str(), bar,
                      "##############################", kBar - bar, "", 100.0 * share, clockText(eta).c_str());
    if (n <= 0) return;
    m_width = std::max(m_width, size_t(n));
    std::fputs(line, stderr);
    std::fflush(stderr);
    g_bar_width.store(m_width);
}

void Progress::finish() {
    if (m_enabled && m_drawn) clearProgressLine();
    m_drawn = false;
    m_enabled = false;
}

static void prettyInto(const nlohmann::ordered_json& j, int indent, std::string& out) {
    const std::string pad(size_t(indent) * 2, ' '), pad_in(size_t(indent + 1) * 2, ' ');
    if (j.is_object()) {
        if (j.empty()) {
            out += "{}";
            return;
        }
        out += "{\n";
        bool first = true;
        for (auto it = j.begin(); it != j.end(); ++it) {
            if (!first) out += ",\n";
            first = false;
            out += pad_in + nlohmann::ordered_json(it.key()).dump() + ": ";
            prettyInto(it.value(), indent + 1, out);
        }
        out += "\n" + pad + "}";
    } else if (j.is_array()) {
        bool scalars = true;
        for (const auto& e : j) scalars = scalars && !e.is_structured();
        if (scalars) {
            out += j.dump();  // compact: "[1.0,0.5,0.25]"
            return;
        }
        out += "[\n";
        for (size_t k = 0; k < j.size(); ++k) {
            out += pad_in;
            prettyInto(j[k], indent + 1, out);
            out += k + 1 < j.size() ? ",\n" : "\n";
        }
        out += pad + "]";
    } else {
        out += j.dump();
    }
}

std::string prettyJson(const nlohmann::ordered_json& j) {
    std::string out;
    prettyInto(j, 0, out);
    out += "\n";
    return out;
}

int batchOutputs(const std::vector<std::string>& inputs, const std::string& dir, const std::string& suffix,
                 const Reporter& rep, std::vector<std::string>& outs) {
    std::set<std::string> stems;
    outs.clear();
    for (const auto& in : inputs) {
        const std::string stem = std::filesystem::path(in).stem().string();
        if (!stems.insert(stem).second)
            return rep.error(kExitUsage, in,
                             "two inputs have the stem '" + stem + "': their outputs would collide in --out-dir");
        outs.push_back((std::filesystem::path(dir) / (stem + suffix)).string());
    }
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return rep.error(kExitOutput, dir, "cannot create the output folder: " + ec.message());
    return 0;
}

Result<std::string> readTextInput(const std::string& path, size_t max_bytes) {
    const bool is_stdin = path == "-";
    const int fd = is_stdin ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        return makeError(
            ErrorCode::InputUnreadable,
            err == ENOENT ? std::string("no such file") : std::string("cannot open: ") + std::strerror(err), path);
    }
    struct FdCloser {
        int fd;
        ~FdCloser() {
            if (fd != STDIN_FILENO) ::close(fd);
        }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode))
        return makeError(ErrorCode::InputUnreadable, "is a directory", path);
    // Read with a cap: a pipe, a device or standard input may never end.
    std::string out;
    std::vector<char> buf(size_t(1) << 16);
    for (;;) {
        const ssize_t n = ::read(fd, buf.data(), buf.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0)
            return makeError(ErrorCode::InputUnreadable, std::string("cannot read: ") + std::strerror(errno), path);
        if (n == 0) break;
        if (out.size() + size_t(n) > max_bytes)
            return makeError(ErrorCode::InputUnreadable,
                             "longer than " + std::to_string(max_bytes >> 20) +
                                 " MiB, the limit of a text input (not a probe document?)",
                             path);
        out.append(buf.data(), size_t(n));
    }
    if (out.empty())
        return makeError(ErrorCode::InputUnreadable,
                         is_stdin ? "no input: standard input is empty" : "no input: the file is empty", path);
    return out;
}

Result<std::vector<std::string>> expandFaces(const std::string& faces) {
    std::vector<std::string> out;
    const size_t pct = faces.find("%s");
    if (pct != std::string::npos) {
        if (faces.find("%s", pct + 2) != std::string::npos)
            return makeError(ErrorCode::InvalidArgument, "--faces pattern must contain exactly one %s");
        for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"})
            out.push_back(faces.substr(0, pct) + f + faces.substr(pct + 2));
        return out;
    }
    size_t start = 0;
    while (true) {
        const size_t comma = faces.find(',', start);
        out.push_back(faces.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (out.size() != 6)
        return makeError(ErrorCode::InvalidArgument,
                         "--faces needs six comma-separated files (+X,-X,+Y,-Y,+Z,-Z) or a pattern with %s; got " +
                             std::to_string(out.size()));
    for (const auto& f : out)
        if (f.empty()) return makeError(ErrorCode::InvalidArgument, "--faces has an empty file name");
    return out;
}

// The numbers of the comma-separated options (shadowbake --sun/--spot/--point/--color/--planar, irradiance --at).
std::optional<std::vector<double>> parseNumbers(const std::string& s, char sep, std::size_t count) {
    std::vector<double> out;
    const char* p = s.data();
    const char* end = s.data() + s.size();
    while (p <= end) {
        const char* q = std::find(p, end, sep);
        double v;
        auto r = std::from_chars(p, q, v);
        if (r.ec != std::errc() || r.ptr != q || !std::isfinite(v)) return std::nullopt;
        out.push_back(v);
        if (q == end) break;
        p = q + 1;
    }
    if (out.size() != count) return std::nullopt;
    return out;
}

}  // namespace probe::cli
