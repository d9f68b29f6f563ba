// SPDX-License-Identifier: Apache-2.0
// The SH JSON document (docs/shproject.md#json-output): writer and reader in one place.
#include <probe/sh_document.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace probe {
namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kChannels[3] = {"r", "g", "b"};

Error bad(std::string message, ErrorCode code = ErrorCode::InputInvalid) {
    return makeError(code, std::move(message), {}, ErrorHint::ShDocument);
}

ojson vec3Json(const glm::dvec3& v) { return {v.x, v.y, v.z}; }

ojson coeffJson(const ShCoeffs& c) {
    ojson a = ojson::array();
    for (const auto& v : c.rgb) a.push_back(vec3Json(v));
    return a;
}

ojson matricesJson(const IrradianceMatrices& m) {
    ojson mats;
    for (int ch = 0; ch < 3; ++ch) {
        ojson rows = ojson::array();
        for (int r = 0; r < 4; ++r) rows.push_back({m.m[ch][0][r], m.m[ch][1][r], m.m[ch][2][r], m.m[ch][3][r]});
        mats[kChannels[ch]] = rows;
    }
    return mats;
}

ojson inputJson(const ShDocumentInput& in) {
    ojson j = {{"path", in.path},
               {"layout", layoutName(in.layout)},
               {"latlongConvention", nullptr},
               {"latlongSource", nullptr},
               {"width", in.width},
               {"height", in.height},
               {"colorspace", in.colorspace}};
    if (in.layout == Layout::LatLong) {
        j["latlongConvention"] = conventionName(in.convention);
        j["latlongSource"] = latLongSourceName(in.source);
    }
    return j;
}

ojson statsJson(const ShDocumentStats& s) {
    return {{"solid_angle", s.solid_angle},
            {"min", vec3Json(s.min)},
            {"max", vec3Json(s.max)},
            {"mean_radiance", vec3Json(s.mean_radiance)},
            {"nonfinite_pixels", s.nonfinite_pixels},
            {"negative_pixels", s.negative_pixels}};
}

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

// docs/sun.md#json
ojson sunJson(const Sun& sun) {
    return {{"to_sun", vec3Json(sun.to_sun)},
            {"direction", vec3Json(sun.direction())},
            {"illuminance", vec3Json(sun.illuminance)},
            {"color", vec3Json(sun.color())},
            {"intensity", sun.intensity()},
            {"angular_radius_deg", sun.angular_radius * kDegPerRad},
            {"solid_angle", sun.solid_angle},
            {"extent_deg", sun.extent * kDegPerRad},
            {"share", sun.share},
            {"texel_count", sun.texel_count}};
}

// ---------------------------------------------------------------------------------------------
// Reading: one checker per value type; `where` is the JSON path of the value.

Result<double> readNumber(const json& v, const std::string& where) {
    if (!v.is_number())
        return bad(where + " is not a number" + (v.is_null() ? " (null: NaN/Inf in the producer?)" : ""));
    const double d = v.get<double>();
    if (!std::isfinite(d)) return bad(where + " is not finite", ErrorCode::NonFinite);
    return d;
}

Result<long long> readCount(const json& v, const std::string& where) {
    if (!v.is_number_integer() || v.get<long long>() < 0) return bad(where + " is not a non-negative integer");
    return v.get<long long>();
}

Result<std::string> readString(const json& v, const std::string& where) {
    if (!v.is_string()) return bad(where + " is not a string");
    return v.get<std::string>();
}

// An array of exactly n finite numbers.
Status readNumbers(const json& v, size_t n, const std::string& where, double* out) {
    if (!v.is_array() || v.size() != n) return bad(where + " is not " + std::to_string(n) + " numbers");
    for (size_t k = 0; k < n; ++k) {
        Result<double> d = readNumber(v[k], where + "[" + std::to_string(k) + "]");
        if (!d) return d.error();
        out[k] = *d;
    }
    return {};
}

Result<glm::dvec3> readVec3(const json& v, const std::string& where) {
    double d[3];
    PROBE_TRY(readNumbers(v, 3, where, d));
    return glm::dvec3(d[0], d[1], d[2]);
}

// (order+1)^2 [r, g, b] triples.
Result<ShCoeffs> readCoeffs(const json& a, const std::string& name) {
    if (!a.is_array()) return bad("\"" + name + "\" is not an array");
    const size_t n = a.size();
    int order = -1;
    for (int k = 0; k <= kMaxShOrder; ++k)
        if (size_t(shCoeffCount(k)) == n) order = k;
    if (order < 0)
        return bad("\"" + name + "\" has " + std::to_string(n) +
                   " coefficients; expected (order+1)^2, e.g. 9 for order 2");
    ShCoeffs c = ShCoeffs::zero(order);
    for (size_t i = 0; i < n; ++i) {
        const std::string where = name + "[" + std::to_string(i) + "]";
        if (!a[i].is_array() || a[i].size() != 3) return bad(where + " is not an [r, g, b] triple");
        Result<glm::dvec3> v = readVec3(a[i], where);
        if (!v) return v.error();
        c.rgb[i] = *v;
    }
    return c;
}

Result<IrradianceMatrices> readMatrices(const json& j) {
    if (!j.is_object()) return bad("\"matrices\" is not an object");
    IrradianceMatrices m{};
    for (int ch = 0; ch < 3; ++ch) {
        const std::string where = std::string("matrices.") + kChannels[ch];
        const auto it = j.find(kChannels[ch]);
        if (it == j.end() || !it->is_array() || it->size() != 4) return bad(where + " is not a 4x4 array");
        for (int r = 0; r < 4; ++r) {
            double row[4];
            PROBE_TRY(readNumbers((*it)[size_t(r)], 4, where + "[" + std::to_string(r) + "]", row));
            for (int k = 0; k < 4; ++k) m.m[size_t(ch)][k][r] = row[k];  // JSON rows, glm [col][row]
        }
    }
    return m;
}

Result<glm::dmat3> readTransform(const json& t) {
    if (!t.is_array() || t.size() != 3) return bad("convention.transform is not a 3x3 array");
    glm::dmat3 m(1.0);
    for (int r = 0; r < 3; ++r) {
        double row[3];
        PROBE_TRY(readNumbers(t[size_t(r)], 3, "convention.transform[" + std::to_string(r) + "]", row));
        for (int k = 0; k < 3; ++k) m[k][r] = row[k];  // JSON rows, glm [col][row]
    }
    return m;
}

// The optional members of "convention"; `order` is set when "order" is present.
Status readConvention(const json& c, ShDocumentConvention& out, std::optional<int>& order) {
    if (!c.is_object()) return bad("\"convention\" is not an object");
    for (const char* fixed : {"frame", "basis", "index"})
        if (c.contains(fixed) && !c[fixed].is_string())
            return bad(std::string("convention.") + fixed + " is not a string");
    if (c.contains("order")) {
        if (!c["order"].is_number_integer()) return bad("convention.order is not an integer");
        order = c["order"].get<int>();
    }
    if (c.contains("window")) {
        Result<std::string> w = readString(c["window"], "convention.window");
        if (!w) return w.error();
        const std::optional<Window> win = parseWindow(*w);
        if (!win || *win == Window::Auto) return bad("convention.window '" + *w + "' is not a window");
        out.window = *win;
    }
    if (c.contains("cutoff") && !c["cutoff"].is_null()) {
        Result<double> d = readNumber(c["cutoff"], "convention.cutoff");
        if (!d) return d.error();
        out.cutoff = *d;
    }
    if (c.contains("transform")) {
        Result<glm::dmat3> t = readTransform(c["transform"]);
        if (!t) return t.error();
        out.transform = *t;
    }
    if (c.contains("workingSpace")) {
        Result<std::string> s = readString(c["workingSpace"], "convention.workingSpace");
        if (!s) return s.error();
        out.working_space = *s;
    }
    return {};
}

Result<ShDocumentInput> readInput(const json& j) {
    if (!j.is_object()) return bad("\"input\" is not an object");
    ShDocumentInput in;
    auto str = [&](const char* key, std::string& dst) -> Status {
        if (!j.contains(key)) return {};
        Result<std::string> s = readString(j[key], std::string("input.") + key);
        if (!s) return s.error();
        dst = *s;
        return {};
    };
    std::string layout, convention;
    PROBE_TRY(str("path", in.path));
    PROBE_TRY(str("layout", layout));
    PROBE_TRY(str("colorspace", in.colorspace));
    if (!layout.empty()) {
        const std::optional<Layout> l = parseLayout(layout);
        if (!l) return bad("input.layout '" + layout + "' is not a layout");
        in.layout = *l;
    }
    if (j.contains("latlongConvention") && !j["latlongConvention"].is_null()) {
        PROBE_TRY(str("latlongConvention", convention));
        const std::optional<LatLongConvention> c = parseConvention(convention);
        if (!c) return bad("input.latlongConvention '" + convention + "' is not a convention");
        in.convention = *c;
    }
    if (j.contains("latlongSource") && !j["latlongSource"].is_null()) {
        std::string source;
        PROBE_TRY(str("latlongSource", source));
        bool known = false;
        for (LatLongSource s :
             {LatLongSource::Option, LatLongSource::Engine, LatLongSource::File, LatLongSource::Default})
            if (source == latLongSourceName(s)) in.source = s, known = true;
        if (!known) return bad("input.latlongSource '" + source + "' is not option, engine, file or default");
    }
    for (auto [key, dst] : {std::pair{"width", &in.width}, std::pair{"height", &in.height}}) {
        if (!j.contains(key)) continue;
        Result<long long> n = readCount(j[key], std::string("input.") + key);
        if (!n) return n.error();
        *dst = int(std::min<long long>(*n, 1 << 30));
    }
    return in;
}

Result<ShDocumentStats> readStats(const json& j) {
    if (!j.is_object()) return bad("\"stats\" is not an object");
    ShDocumentStats s;
    if (j.contains("solid_angle")) {
        Result<double> d = readNumber(j["solid_angle"], "stats.solid_angle");
        if (!d) return d.error();
        s.solid_angle = *d;
    }
    for (auto [key, dst] :
         {std::pair{"min", &s.min}, std::pair{"max", &s.max}, std::pair{"mean_radiance", &s.mean_radiance}}) {
        if (!j.contains(key)) continue;
        Result<glm::dvec3> v = readVec3(j[key], std::string("stats.") + key);
        if (!v) return v.error();
        *dst = *v;
    }
    for (auto [key, dst] :
         {std::pair{"nonfinite_pixels", &s.nonfinite_pixels}, std::pair{"negative_pixels", &s.negative_pixels}}) {
        if (!j.contains(key)) continue;
        Result<long long> n = readCount(j[key], std::string("stats.") + key);
        if (!n) return n.error();
        *dst = *n;
    }
    return s;
}

Result<Sun> readSun(const json& j) {
    if (!j.is_object()) return bad("\"sun\" is neither null nor an object");
    for (const char* key : {"to_sun", "illuminance", "angular_radius_deg"})
        if (!j.contains(key)) return bad(std::string("sun.") + key + " is missing");
    Sun sun;
    Result<glm::dvec3> to = readVec3(j["to_sun"], "sun.to_sun");
    if (!to) return to.error();
    if (!(std::abs(glm::length(*to) - 1.0) <= 1e-6)) return bad("sun.to_sun is not a unit vector");
    sun.to_sun = glm::normalize(*to);
    Result<glm::dvec3> e = readVec3(j["illuminance"], "sun.illuminance");
    if (!e) return e.error();
    if (!(e->x >= 0.0 && e->y >= 0.0 && e->z >= 0.0)) return bad("sun.illuminance is negative");
    sun.illuminance = *e;
    Result<double> r = readNumber(j["angular_radius_deg"], "sun.angular_radius_deg");
    if (!r) return r.error();
    if (!(*r >= 0.0 && *r <= 45.0)) return bad("sun.angular_radius_deg is not in [0, 45]");
    sun.angular_radius = *r / kDegPerRad;
    sun.solid_angle = 2.0 * 3.14159265358979323846 * (1.0 - std::cos(sun.angular_radius));
    for (auto [key, dst] : {std::pair{"extent_deg", &sun.extent}, std::pair{"share", &sun.share}}) {
        if (!j.contains(key)) continue;
        Result<double> d = readNumber(j[key], std::string("sun.") + key);
        if (!d) return d.error();
        *dst = *d;
    }
    sun.extent /= kDegPerRad;
    if (j.contains("texel_count")) {
        Result<long long> n = readCount(j["texel_count"], "sun.texel_count");
        if (!n) return n.error();
        sun.texel_count = *n;
    }
    return sun;
}

// "sun", "sunReason" and the extraction options of "convention".
Result<ShDocumentSun> readSunMembers(const json& j) {
    ShDocumentSun out;
    if (!j["sun"].is_null()) {
        Result<Sun> sun = readSun(j["sun"]);
        if (!sun) return sun.error();
        out.sun = *sun;
    }
    if (j.contains("sunReason")) {
        Result<std::string> r = readString(j["sunReason"], "sunReason");
        if (!r) return r.error();
        out.reason = *r;
    }
    const json* c = j.contains("convention") ? &j["convention"] : nullptr;
    for (auto [key, dst] :
         {std::pair{"sunThreshold", &out.options.threshold}, std::pair{"sunMaxRadius", &out.options.max_radius_deg},
          std::pair{"sunMinShare", &out.options.min_share}}) {
        if (!c || !c->contains(key)) continue;
        Result<double> d = readNumber((*c)[key], std::string("convention.") + key);
        if (!d) return d.error();
        *dst = *d;
    }
    return out;
}

// The members of the document that parse() reads, once the JSON is an object.
Status readMembers(const json& j, ShDocument& doc) {
    if (j.contains("generator")) {
        Result<std::string> g = readString(j["generator"], "generator");
        if (!g) return g.error();
        doc.generator = *g;
    }
    std::optional<int> order;
    if (j.contains("convention")) PROBE_TRY(readConvention(j["convention"], doc.convention, order));
    for (auto [key, dst] : {std::pair{"radiance", &doc.radiance}, std::pair{"irradiance", &doc.irradiance}}) {
        if (!j.contains(key)) continue;
        Result<ShCoeffs> c = readCoeffs(j[key], key);
        if (!c) return c.error();
        *dst = std::move(*c);
    }
    if (doc.radiance && doc.irradiance && doc.radiance->order != doc.irradiance->order)
        return bad("\"irradiance\" and \"radiance\" have different coefficient counts");
    const ShCoeffs* coeffs = doc.radiance ? &*doc.radiance : doc.irradiance ? &*doc.irradiance : nullptr;
    if (coeffs && order && *order != coeffs->order)
        return bad("convention.order does not match the " + std::to_string(coeffs->rgb.size()) + " " +
                   (doc.radiance ? "radiance" : "irradiance") + " coefficients");
    doc.convention.order = coeffs ? coeffs->order : order.value_or(doc.convention.order);
    if (j.contains("matrices")) {
        Result<IrradianceMatrices> m = readMatrices(j["matrices"]);
        if (!m) return m.error();
        doc.matrices = *m;
    }
    if (j.contains("input")) {
        Result<ShDocumentInput> in = readInput(j["input"]);
        if (!in) return in.error();
        doc.input = std::move(*in);
    }
    if (j.contains("stats")) {
        Result<ShDocumentStats> s = readStats(j["stats"]);
        if (!s) return s.error();
        doc.stats = *s;
    }
    if (j.contains("sun")) {
        Result<ShDocumentSun> s = readSunMembers(j);
        if (!s) return s.error();
        doc.sun = std::move(*s);
    }
    return {};
}

}  // namespace

ShDocument ShDocument::fromRadiance(std::string generator, const ShCoeffs& radiance, ShDocumentConvention convention) {
    ShDocument doc;
    doc.generator = std::move(generator);
    doc.convention = std::move(convention);
    doc.convention.order = radiance.order;
    doc.radiance = radiance;
    doc.irradiance = irradianceFromRadiance(radiance);
    doc.matrices = irradianceMatrices(radiance);
    return doc;
}

ojson ShDocument::conventionJson() const {
    ojson tr = ojson::array();
    const glm::dmat3& t = convention.transform;
    for (int r = 0; r < 3; ++r) tr.push_back({t[0][r], t[1][r], t[2][r]});
    ojson cutoff = nullptr;
    if (convention.window != Window::None) cutoff = convention.cutoff.value_or(0.0);
    ojson c = {{"frame", convention.frame},
               {"basis", convention.basis},
               {"order", convention.order},
               {"index", convention.index},
               {"window", windowName(convention.window)},
               {"cutoff", cutoff},
               {"transform", tr},
               {"workingSpace", convention.working_space}};
    if (sun) {
        c["radianceOf"] = sun->sun ? "residual" : "map";
        c["sunThreshold"] = sun->options.threshold;
        c["sunMaxRadius"] = sun->options.max_radius_deg;
        c["sunMinShare"] = sun->options.min_share;
    }
    return c;
}

ojson ShDocument::toJson() const {
    ojson doc = {{"generator", generator}};
    if (input) doc["input"] = inputJson(*input);
    doc["convention"] = conventionJson();
    if (radiance) doc["radiance"] = coeffJson(*radiance);
    if (irradiance) doc["irradiance"] = coeffJson(*irradiance);
    if (matrices) doc["matrices"] = matricesJson(*matrices);
    if (sun) {
        doc["sun"] = sun->sun ? sunJson(*sun->sun) : ojson(nullptr);
        if (!sun->sun) doc["sunReason"] = sun->reason;
    }
    if (stats) doc["stats"] = statsJson(*stats);
    return doc;
}

Result<ojson> ShDocument::toProfileJson(ShProfile profile, UnityFrame frame) const {
    if (!radiance) return makeError(ErrorCode::InvalidArgument, "the SH document has no radiance coefficients");
    Result<ojson> data = shProfileData(profile, *radiance, frame);
    if (!data) return data.error();
    ojson doc{{"generator", generator}};
    if (input) doc["input"] = inputJson(*input);
    doc["convention"] = conventionJson();
    doc["profile"] = shProfileName(profile);
    doc["data"] = std::move(*data);
    if (sun && sun->sun) {
        Result<ojson> s = shProfileSun(profile, *sun->sun, frame);
        if (!s) return s.error();
        doc["sun"] = std::move(*s);
    } else if (sun) {
        doc["sun"] = nullptr;
        doc["sunReason"] = sun->reason;
    }
    return doc;
}

Result<ShDocument> ShDocument::parse(std::string_view text) {
    const json j = json::parse(text, nullptr, false);
    if (j.is_discarded()) {
        const bool nan = text.find("NaN") != std::string_view::npos || text.find("Infinity") != std::string_view::npos;
        return bad(nan ? "coefficients contain NaN or Infinity (not valid JSON; the producer had non-finite values)"
                       : "malformed JSON");
    }
    if (!j.is_object()) return bad("the document is not a JSON object");
    ShDocument doc;
    PROBE_TRY(readMembers(j, doc));
    return doc;
}

}  // namespace probe
