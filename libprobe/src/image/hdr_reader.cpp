// SPDX-License-Identifier: Apache-2.0
// Streaming readers for Radiance .hdr (RGBE / XYZE) and PFM: the one hand-written codec of the
// project (docs/conventions.md#input-errors-exit-codes-and-limits), written defensively and fuzzed (fuzz/).
//
// Radiance format: Greg Ward, "Real Pixels" (Graphics Gems II, 1991) and the Radiance file
// format notes (radsite.lbl.gov, "The RADIANCE Picture File Format"): a text header ended by an
// empty line, a resolution string such as "-Y 512 +X 1024", then scanlines of 4-byte RGBE
// pixels, each scanline flat, old-style run-length encoded (1,1,1,n repeat markers) or
// new-style RLE (marker 2,2,hi,lo then four channel planes of runs/literals).
// Pixel value: e == 0 ? 0 : m * 2^(e - 136)  (Ward's rgbe2float, no +0.5 dither).
// PFM: "PF" (RGB) or "Pf" (grey), "W H", a scale whose sign gives the byte order
// (negative = little-endian), then float rows from the BOTTOM of the image upwards.
#include "image/hdr_reader.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <sys/stat.h>

namespace probe::detail {

namespace {

constexpr size_t kMaxHeaderBytes = 1 << 16;  // a Radiance header is a few hundred bytes
constexpr long long kMaxDimension = (1LL << 31) - 1;

// CIE XYZ -> linear Rec.709/sRGB primaries (D65), the standard matrix (IEC 61966-2-1 /
// Lindbloom). XYZE pixels are converted with it; Radiance's equal-energy white is not adapted.
constexpr double kXyzToRec709[3][3] = {
    {3.2404542, -1.5371385, -0.4985314}, {-0.9692660, 1.8760108, 0.0415560}, {0.0556434, -0.2040259, 1.0572252}};

// A buffered byte reader over a FILE* that reports EOF instead of throwing.
class ByteSource {
public:
    ByteSource() = default;
    ByteSource(const ByteSource&) = delete;
    ByteSource& operator=(const ByteSource&) = delete;
    ~ByteSource() {
        if (m_f) std::fclose(m_f);
    }
    bool open(const std::string& path) {
        m_f = std::fopen(path.c_str(), "rb");
        if (!m_f) return false;
        struct stat st {};
        if (::fstat(::fileno(m_f), &st) == 0) m_size = (long long)st.st_size;
        return true;
    }
    long long size() const { return m_size; }
    long long tell() const { return m_base + (long long)m_pos; }
    // -1 at end of file.
    int get() {
        if (m_pos == m_len && !fill()) return -1;
        return m_buf[m_pos++];
    }
    bool read(void* dst, size_t n) {
        auto* out = static_cast<unsigned char*>(dst);
        while (n > 0) {
            if (m_pos == m_len && !fill()) return false;
            const size_t k = std::min(n, m_len - m_pos);
            std::memcpy(out, m_buf.data() + m_pos, k);
            m_pos += k;
            out += k;
            n -= k;
        }
        return true;
    }
    bool seek(long long offset) {
        if (offset >= m_base && offset <= m_base + (long long)m_len) {
            m_pos = size_t(offset - m_base);
            return true;
        }
        if (::fseeko(m_f, off_t(offset), SEEK_SET) != 0) return false;
        m_base = offset;
        m_pos = m_len = 0;
        return true;
    }

private:
    bool fill() {
        m_base += (long long)m_len;
        m_pos = 0;
        m_len = std::fread(m_buf.data(), 1, m_buf.size(), m_f);
        return m_len > 0;
    }
    FILE* m_f = nullptr;
    long long m_size = -1;
    std::array<unsigned char, 1 << 16> m_buf{};
    size_t m_pos = 0, m_len = 0;
    long long m_base = 0;  // file offset of m_buf[0]
};

Error tooManyPixels(long long w, long long h, long long max_pixels, const std::string& path) {
    return makeError(ErrorCode::InputInvalid,
                     "image is " + std::to_string(w) + "x" + std::to_string(h) + " = " + std::to_string(w * h) +
                         " pixels, more than the limit of " + std::to_string(max_pixels),
                     path, ErrorHint::MaxPixels);
}

// Parses a positive decimal integer token (no sign), with overflow checking.
bool parseDimension(std::string_view tok, long long& out) {
    if (tok.empty() || tok.size() > 12 || tok[0] < '0' || tok[0] > '9') return false;
    long long v = 0;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec != std::errc() || p != tok.data() + tok.size()) return false;
    out = v;
    return true;
}

bool parseDouble(std::string_view tok, double& out) {
    // from_chars is locale-independent; it does not accept a leading '+', strip one.
    if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
    if (tok.empty()) return false;
    auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), out);
    return ec == std::errc() && p == tok.data() + tok.size();
}

std::vector<std::string_view> splitWords(std::string_view s) {
    std::vector<std::string_view> words;
    size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n')) ++i;
        size_t j = i;
        while (j < s.size() && !(s[j] == ' ' || s[j] == '\t' || s[j] == '\r' || s[j] == '\n')) ++j;
        if (j > i) words.push_back(s.substr(i, j - i));
        i = j;
    }
    return words;
}

// ---------------------------------------------------------------------------------------------
// Radiance .hdr

struct Orientation {
    bool major_is_y = true;  // scanlines run along X (rows) when the first axis is Y
    bool major_plus = false;
    bool minor_plus = true;
};

class HdrReader final : public ImageReader {
public:
    Status init(const std::string& path, const ReadOptions& opt);
    Status readRows(int y0, int count, float* out) override;

private:
    Error corrupt(const std::string& what) const {
        return makeError(ErrorCode::InputUnreadable, "corrupt Radiance HDR: " + what, m_info.path);
    }
    Error truncated() const {
        return makeError(ErrorCode::InputUnreadable,
                         "truncated Radiance HDR (scanline " + std::to_string(m_next_scanline) + " of " +
                             std::to_string(m_scanlines) + ")",
                         m_info.path);
    }
    Status decodeScanline(std::vector<unsigned char>& line);
    void toFloat(const unsigned char* rgbe, float* rgb) const;
    bool streaming() const { return m_orient.major_is_y && !m_orient.major_plus; }

    ByteSource m_src;
    Orientation m_orient;
    int m_scanline_len = 0;  // pixels per scanline
    int m_scanlines = 0;
    int m_next_scanline = 0;
    int m_next_row = 0;
    bool m_xyze = false;
    float m_inv_exposure = 1.0f;
    std::array<float, 256> m_scale{};    // 2^(e - 136) / exposure, exact (a product of powers of two)
    std::vector<unsigned char> m_line;   // one scanline of RGBE (streaming)
    std::vector<unsigned char> m_whole;  // every scanline (orientations that need the whole image)
};

// The PRIMARIES= value when it is a plausible gamut other than the default. Optional in a file:
// Radiance's default primaries are (close to) Rec.709, and files in the wild carry placeholders
// such as "0 0 0 0 0 0 0 0" (Photoshop). Recorded only when plausible and non-default, so the
// caller can convert.
std::optional<std::array<float, 8>> nonDefaultPrimaries(std::string_view value) {
    auto words = splitWords(value);
    std::array<float, 8> p{};
    bool ok = words.size() == 8;
    for (size_t k = 0; ok && k < 8; ++k) {
        double v = 0;
        ok = parseDouble(words[k], v) && v > 0.0 && v < 1.0;
        p[k] = float(v);
    }
    const std::array<float, 8> radiance_default = {0.640f, 0.330f, 0.290f, 0.600f, 0.150f, 0.060f, 0.333f, 0.333f};
    const std::array<float, 8> rec709 = {0.640f, 0.330f, 0.300f, 0.600f, 0.150f, 0.060f, 0.3127f, 0.3290f};
    auto near = [&](const std::array<float, 8>& q) {
        for (size_t k = 0; k < 8; ++k)
            if (std::fabs(p[k] - q[k]) > 2e-3f) return false;
        return true;
    };
    if (ok && !near(radiance_default) && !near(rec709)) return p;
    return std::nullopt;
}

Status HdrReader::init(const std::string& path, const ReadOptions& opt) {
    m_info.path = path;
    m_info.format = "hdr";
    m_info.file_channels = 3;
    if (!m_src.open(path))
        return makeError(ErrorCode::InputUnreadable, std::string("cannot open: ") + std::strerror(errno), path);

    // Header: lines up to the first empty line.
    std::string line;
    size_t header_bytes = 0;
    bool first = true, have_format = false;
    double exposure = 1.0;
    for (;;) {
        line.clear();
        int c;
        while ((c = m_src.get()) >= 0 && c != '\n') {
            line.push_back(char(c));
            if (++header_bytes > kMaxHeaderBytes) return corrupt("header longer than 64 KiB (not a Radiance file?)");
        }
        ++header_bytes;
        if (c < 0) return makeError(ErrorCode::InputUnreadable, "truncated Radiance HDR (header has no end)", path);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (first) {
            first = false;  // "#?RADIANCE" / "#?RGBE" (checked by the dispatcher)
            continue;
        }
        if (line.empty()) break;
        std::string_view l(line);
        if (l.rfind("FORMAT=", 0) == 0) {
            std::string_view fmt = l.substr(7);
            while (!fmt.empty() && (fmt.back() == ' ' || fmt.back() == '\t')) fmt.remove_suffix(1);
            if (fmt == "32-bit_rle_rgbe") {
                m_xyze = false;
            } else if (fmt == "32-bit_rle_xyze") {
                m_xyze = true;
            } else {
                return makeError(ErrorCode::Unsupported,
                                 "Radiance FORMAT=" + std::string(fmt) +
                                     " is not supported (only 32-bit_rle_rgbe and 32-bit_rle_xyze)",
                                 path);
            }
            have_format = true;
        } else if (l.rfind("EXPOSURE=", 0) == 0) {
            // Radiance: pixel values were multiplied by each EXPOSURE; divide the product out.
            auto words = splitWords(l.substr(9));
            double e = 0.0;
            if (words.size() != 1 || !parseDouble(words[0], e) || !std::isfinite(e) || e <= 0.0)
                return makeError(ErrorCode::InputInvalid,
                                 "EXPOSURE=" + std::string(l.substr(9)) + " is not a positive number", path);
            exposure *= e;
        } else if (l.rfind("PRIMARIES=", 0) == 0) {
            if (auto p = nonDefaultPrimaries(l.substr(10))) m_info.chromaticities = *p;
        }
        // Everything else (comments, GAMMA=, SOFTWARE=, VIEW=, PIXASPECT=, COLORCORR=, ...) is
        // tolerated and ignored.
    }
    (void)have_format;  // Radiance treats a missing FORMAT= as RGBE
    m_info.exposure = exposure;
    m_inv_exposure = float(1.0 / exposure);
    if (!std::isfinite(m_inv_exposure) || m_inv_exposure <= 0.0f)
        return makeError(ErrorCode::InputInvalid, "EXPOSURE product " + std::to_string(exposure) + " is out of range",
                         path);
    for (int e = 0; e < 256; ++e) m_scale[size_t(e)] = std::ldexp(1.0f, e - (128 + 8)) * m_inv_exposure;

    // Resolution string: "[+-][XY] N [+-][XY] M", first axis the major (scanline order) one.
    line.clear();
    int c;
    while ((c = m_src.get()) >= 0 && c != '\n') {
        line.push_back(char(c));
        if (line.size() > 256) return corrupt("resolution line too long");
    }
    if (c < 0 && line.empty())
        return makeError(ErrorCode::InputUnreadable, "truncated Radiance HDR (no resolution line)", path);
    auto words = splitWords(line);
    auto axis = [](std::string_view w, char& name, bool& plus) {
        if (w.size() != 2 || (w[0] != '+' && w[0] != '-') || (w[1] != 'X' && w[1] != 'Y')) return false;
        plus = w[0] == '+';
        name = w[1];
        return true;
    };
    char a0 = 0, a1 = 0;
    bool p0 = false, p1 = false;
    long long n0 = 0, n1 = 0;
    if (words.size() != 4 || !axis(words[0], a0, p0) || !axis(words[2], a1, p1) || a0 == a1 ||
        !parseDimension(words[1], n0) || !parseDimension(words[3], n1))
        return corrupt("bad resolution line '" + line.substr(0, 64) + "'");
    m_orient.major_is_y = a0 == 'Y';
    m_orient.major_plus = p0;
    m_orient.minor_plus = p1;
    const long long w = m_orient.major_is_y ? n1 : n0;
    const long long h = m_orient.major_is_y ? n0 : n1;
    if (w <= 0 || h <= 0)
        return makeError(ErrorCode::InputInvalid, "image is " + std::to_string(w) + "x" + std::to_string(h) + " pixels",
                         path);
    if (w > kMaxDimension || h > kMaxDimension || w * h > opt.max_pixels)
        return tooManyPixels(w, h, opt.max_pixels, path);
    m_info.width = int(w);
    m_info.height = int(h);
    m_scanlines = int(n0);
    m_scanline_len = int(n1);
    // A scanline needs at least 4 bytes (one pixel or an RLE marker): a cheap size check that
    // catches most truncations before anything is decoded.
    if (m_src.size() >= 0 && m_src.size() - m_src.tell() < 4LL * m_scanlines)
        return makeError(ErrorCode::InputUnreadable,
                         "truncated Radiance HDR (" + std::to_string(m_src.size() - m_src.tell()) +
                             " bytes of pixel data for " + std::to_string(m_scanlines) + " scanlines)",
                         path);
    return {};
}

// Decodes the next scanline (flat, old-style RLE or new-style RLE) into line (len * 4 bytes on
// success). The buffer grows only as data decodes, so a tiny file that claims a huge scanline
// fails before it allocates much.
Status HdrReader::decodeScanline(std::vector<unsigned char>& line) {
    const int len = m_scanline_len;
    unsigned char px[4];
    if (!m_src.read(px, 4)) return truncated();
    if (len >= 8 && len < 0x8000 && px[0] == 2 && px[1] == 2 && !(px[2] & 0x80)) {
        line.resize(size_t(len) * 4);
        unsigned char* rgbe = line.data();
        // New-style RLE: four planes, each runs (count > 128: count-128 copies of one byte) and
        // literals (count bytes). A run or literal past the scanline end is corruption.
        if (((px[2] << 8) | px[3]) != len)
            return corrupt("scanline " + std::to_string(m_next_scanline) + " has length " +
                           std::to_string((px[2] << 8) | px[3]) + ", expected " + std::to_string(len));
        for (int ch = 0; ch < 4; ++ch) {
            int p = 0;
            while (p < len) {
                const int count = m_src.get();
                if (count < 0) return truncated();
                if (count > 128) {
                    const int n = count - 128;
                    const int v = m_src.get();
                    if (v < 0) return truncated();
                    if (n > len - p) return corrupt("run past the end of scanline " + std::to_string(m_next_scanline));
                    for (int k = 0; k < n; ++k) rgbe[(p + k) * 4 + ch] = (unsigned char)v;
                    p += n;
                } else {
                    if (count == 0 || count > len - p)
                        return corrupt("bad literal count in scanline " + std::to_string(m_next_scanline));
                    for (int k = 0; k < count; ++k) {
                        const int v = m_src.get();
                        if (v < 0) return truncated();
                        rgbe[(p + k) * 4 + ch] = (unsigned char)v;
                    }
                    p += count;
                }
            }
        }
        return {};
    }
    // Flat pixels, with old-style repeat markers (1,1,1,n): repeat the previous pixel n << shift
    // times, the shift growing by 8 for consecutive markers.
    int p = 0;
    int shift = 0;
    auto reserve = [&](long long pixels) {
        if ((long long)line.size() < pixels * 4)
            line.resize(
                size_t(std::min<long long>(len, std::max<long long>(pixels, 2 * (long long)line.size() / 4 + 256))) *
                4);
        return line.data();
    };
    unsigned char* rgbe = reserve(1);
    for (bool have = true;; have = false) {
        if (!have && !m_src.read(px, 4)) return truncated();
        if (px[0] == 1 && px[1] == 1 && px[2] == 1) {
            if (p == 0) return corrupt("repeat marker at the start of scanline " + std::to_string(m_next_scanline));
            if (shift > 24) return corrupt("repeat count overflow in scanline " + std::to_string(m_next_scanline));
            const long long n = (long long)px[3] << shift;
            if (n > len - p) return corrupt("run past the end of scanline " + std::to_string(m_next_scanline));
            rgbe = reserve(p + n);
            for (long long k = 0; k < n; ++k) std::memcpy(rgbe + (p + k) * 4, rgbe + (p - 1) * 4, 4);
            p += int(n);
            shift += 8;
        } else {
            rgbe = reserve(p + 1);
            std::memcpy(rgbe + size_t(p) * 4, px, 4);
            ++p;
            shift = 0;
        }
        if (p >= len) return {};
    }
}

void HdrReader::toFloat(const unsigned char* rgbe, float* rgb) const {
    if (rgbe[3] == 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    const float f = m_scale[rgbe[3]];
    float v[3] = {float(rgbe[0]) * f, float(rgbe[1]) * f, float(rgbe[2]) * f};
    if (m_xyze) {
        for (int r = 0; r < 3; ++r)
            rgb[r] = float(kXyzToRec709[r][0] * v[0] + kXyzToRec709[r][1] * v[1] + kXyzToRec709[r][2] * v[2]);
    } else {
        rgb[0] = v[0];
        rgb[1] = v[1];
        rgb[2] = v[2];
    }
}

Status HdrReader::readRows(int y0, int count, float* out) {
    if (y0 < 0 || count <= 0 || (long long)y0 + count > m_info.height)
        return makeError(ErrorCode::InvalidArgument, "rows outside the image", m_info.path);
    if (y0 < m_next_row)
        return makeError(ErrorCode::InvalidArgument, "rows must be requested in increasing order", m_info.path);
    const int w = m_info.width, h = m_info.height;
    if (streaming()) {
        // "-Y H +X W" (standard) or "-Y H -X W": one scanline per row, top first.
        while (m_next_row < y0 + count) {
            if (Status st = decodeScanline(m_line); !st) return st;
            ++m_next_scanline;
            const int row = m_next_row++;
            if (row < y0) continue;  // rows skipped by the caller
            float* dst = out + size_t(row - y0) * size_t(w) * 3;
            for (int i = 0; i < w; ++i) {
                const int p = m_orient.minor_plus ? i : w - 1 - i;
                toFloat(&m_line[size_t(p) * 4], dst + size_t(i) * 3);
            }
        }
        return {};
    }
    // Bottom-up or transposed: decode every scanline once (4 bytes per pixel, bounded by
    // max_pixels), growing the buffer as data actually decodes.
    if (m_next_scanline < m_scanlines) {
        while (m_next_scanline < m_scanlines) {
            if (Status st = decodeScanline(m_line); !st) {
                m_whole.clear();
                m_whole.shrink_to_fit();
                return st;
            }
            m_whole.insert(m_whole.end(), m_line.begin(), m_line.end());
            ++m_next_scanline;
        }
        std::vector<unsigned char>().swap(m_line);
    }
    for (int j = y0; j < y0 + count; ++j) {
        float* dst = out + size_t(j - y0) * size_t(w) * 3;
        for (int i = 0; i < w; ++i) {
            int s, p;
            if (m_orient.major_is_y) {
                s = m_orient.major_plus ? h - 1 - j : j;
                p = m_orient.minor_plus ? i : w - 1 - i;
            } else {
                s = m_orient.major_plus ? i : w - 1 - i;
                p = m_orient.minor_plus ? h - 1 - j : j;
            }
            toFloat(&m_whole[(size_t(s) * size_t(m_scanline_len) + size_t(p)) * 4], dst + size_t(i) * 3);
        }
    }
    m_next_row = y0 + count;
    return {};
}

// ---------------------------------------------------------------------------------------------
// PFM

class PfmReader final : public ImageReader {
public:
    Status init(const std::string& path, const ReadOptions& opt);
    Status readRows(int y0, int count, float* out) override;

private:
    ByteSource m_src;
    int m_channels = 3;
    bool m_little = true;
    long long m_data_start = 0;
    std::vector<float> m_row;
};

Status PfmReader::init(const std::string& path, const ReadOptions& opt) {
    m_info.path = path;
    m_info.format = "pfm";
    if (!m_src.open(path))
        return makeError(ErrorCode::InputUnreadable, std::string("cannot open: ") + std::strerror(errno), path);
    // Tokens: magic, width, height, scale, each separated by whitespace; exactly one whitespace
    // byte follows the scale, then the binary data.
    auto isSpace = [](int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    std::string tokens[4];
    for (int t = 0; t < 4; ++t) {
        int c;
        while ((c = m_src.get()) >= 0 && isSpace(c)) {
            if (m_src.tell() > 4096) break;
        }
        while (c >= 0 && !isSpace(c)) {
            tokens[t].push_back(char(c));
            if (tokens[t].size() > 64) return makeError(ErrorCode::InputUnreadable, "corrupt PFM header", path);
            c = m_src.get();
        }
        if (c < 0) return makeError(ErrorCode::InputUnreadable, "truncated PFM header", path);
    }
    if (tokens[0] != "PF" && tokens[0] != "Pf")
        return makeError(ErrorCode::InputUnreadable, "corrupt PFM header", path);
    m_channels = tokens[0] == "PF" ? 3 : 1;
    long long w = 0, h = 0;
    double scale = 0.0;
    if (!parseDimension(tokens[1], w) || !parseDimension(tokens[2], h) || !parseDouble(tokens[3], scale))
        return makeError(ErrorCode::InputUnreadable,
                         "corrupt PFM header '" + tokens[0] + " " + tokens[1] + " " + tokens[2] + " " + tokens[3] + "'",
                         path);
    if (w <= 0 || h <= 0)
        return makeError(ErrorCode::InputInvalid, "image is " + std::to_string(w) + "x" + std::to_string(h) + " pixels",
                         path);
    if (w > kMaxDimension || h > kMaxDimension || w * h > opt.max_pixels)
        return tooManyPixels(w, h, opt.max_pixels, path);
    if (!std::isfinite(scale) || scale == 0.0)
        return makeError(ErrorCode::InputInvalid, "PFM scale " + tokens[3] + " must be a non-zero number", path);
    // The sign gives the byte order; the magnitude is not applied (as OpenImageIO and most
    // readers do; writers put 1.0).
    m_little = scale < 0.0;
    m_info.width = int(w);
    m_info.height = int(h);
    m_info.file_channels = m_channels;
    m_data_start = m_src.tell();
    const long long need = w * h * m_channels * 4;
    if (m_src.size() >= 0 && m_src.size() - m_data_start < need)
        return makeError(ErrorCode::InputUnreadable,
                         "truncated PFM (" + std::to_string(m_src.size() - m_data_start) +
                             " bytes of pixel data, expected " + std::to_string(need) + ")",
                         path);
    m_row.resize(size_t(w) * size_t(m_channels));
    return {};
}

Status PfmReader::readRows(int y0, int count, float* out) {
    if (y0 < 0 || count <= 0 || (long long)y0 + count > m_info.height)
        return makeError(ErrorCode::InvalidArgument, "rows outside the image", m_info.path);
    const size_t w = size_t(m_info.width);
    const long long row_bytes = (long long)w * m_channels * 4;
    constexpr bool kHostLittle = std::endian::native == std::endian::little;
    for (int j = y0; j < y0 + count; ++j) {
        // Rows are stored bottom-up: image row j is file row H-1-j.
        const long long file_row = (long long)m_info.height - 1 - j;
        if (!m_src.seek(m_data_start + file_row * row_bytes) || !m_src.read(m_row.data(), size_t(row_bytes)))
            return makeError(ErrorCode::InputUnreadable, "truncated PFM (row " + std::to_string(j) + ")", m_info.path);
        if (m_little != kHostLittle) {
            for (float& f : m_row) {
                uint32_t u;
                std::memcpy(&u, &f, 4);
                u = __builtin_bswap32(u);
                std::memcpy(&f, &u, 4);
            }
        }
        float* dst = out + size_t(j - y0) * w * 3;
        if (m_channels == 3) {
            std::memcpy(dst, m_row.data(), w * 3 * sizeof(float));
        } else {
            for (size_t i = 0; i < w; ++i) dst[3 * i] = dst[3 * i + 1] = dst[3 * i + 2] = m_row[i];
        }
    }
    return {};
}

}  // namespace

Result<std::unique_ptr<ImageReader>> openHdrReader(const std::string& path, const ReadOptions& opt) {
    auto r = std::make_unique<HdrReader>();
    if (Status st = r->init(path, opt); !st) return st.error();
    return std::unique_ptr<ImageReader>(std::move(r));
}

Result<std::unique_ptr<ImageReader>> openPfmReader(const std::string& path, const ReadOptions& opt) {
    auto r = std::make_unique<PfmReader>();
    if (Status st = r->init(path, opt); !st) return st.error();
    return std::unique_ptr<ImageReader>(std::move(r));
}

}  // namespace probe::detail
