// SPDX-License-Identifier: Apache-2.0
// The SH JSON document (docs/shproject.md#json-output): written by shproject, read by irradiance
// and probeview. This module is its one owner: ShDocument::toJson() writes it, ShDocument::parse()
// reads it and checks the type of every member it knows; consumers then ask for the members they
// need. The engine-profile document (docs/profiles.md) shares its "generator" and "convention".
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/sh.h>
#include <probe/sh_profiles.h>
#include <probe/sun.h>

namespace probe {

/// The "input" member: the environment map the coefficients were projected from.
struct ShDocumentInput {
    std::string path;
    Layout layout = Layout::LatLong;
    LatLongConvention convention = LatLongConvention::Gltf;  ///< "latlongConvention" (null unless lat-long)
    LatLongSource source = LatLongSource::Default;           ///< "latlongSource" (null unless lat-long)
    int width = 0, height = 0;
    std::string colorspace;  ///< the colour space converted from
};

/// The "convention" member.
struct ShDocumentConvention {
    std::string frame = "gltf: right-handed, +Y up";
    std::string basis = "real SH, no Condon-Shortley";
    std::string index = "l*(l+1)+m";
    int order = 2;
    Window window = Window::None;  ///< the window applied to the coefficients (never Auto)
    std::optional<double> cutoff;  ///< its cutoff; "cutoff" is written null for Window::None
    glm::dmat3 transform{1.0};     ///< d_world = transform * d_layout of the input map
    std::string working_space = "lin_rec709";
};

/// The "stats" member: ProjectionStats without the first non-finite position.
struct ShDocumentStats {
    double solid_angle = 0.0;
    glm::dvec3 min{0.0}, max{0.0}, mean_radiance{0.0};
    long long nonfinite_pixels = 0, negative_pixels = 0;
};

/// The sun extraction of the document (docs/sun.md#json): the options it ran with, and the sun or
/// the reason there is none. When a sun is there, "radiance" and what derives from it are the
/// residual's (convention "radianceOf": "residual"; "map" otherwise).
struct ShDocumentSun {
    SunOptions options;
    std::optional<Sun> sun;
    std::string reason;  ///< why there is no sun
};

/// The document. A member that parse() did not find is std::nullopt (a consumer reports the one it
/// needs as missing); toJson() writes the members that are set, in the order of
/// docs/shproject.md#json-output.
struct ShDocument {
    std::string generator;  ///< "TOOL VERSION"
    std::optional<ShDocumentInput> input;
    ShDocumentConvention convention;
    std::optional<ShCoeffs> radiance;            ///< windowed radiance L_lm, (order+1)^2 triples
    std::optional<ShCoeffs> irradiance;          ///< E_lm = A_l L_lm
    std::optional<IrradianceMatrices> matrices;  ///< Ramamoorthi-Hanrahan E(n) = (n,1)^T M (n,1)
    std::optional<ShDocumentStats> stats;
    std::optional<ShDocumentSun> sun;  ///< present when the sun was extracted (or looked for)

    /// A document of windowed radiance with what derives from it: irradiance and matrices, and
    /// convention.order = radiance.order.
    static ShDocument fromRadiance(std::string generator, const ShCoeffs& radiance, ShDocumentConvention convention);

    /// The JSON of the document.
    nlohmann::ordered_json toJson() const;
    /// The "convention" member alone.
    nlohmann::ordered_json conventionJson() const;
    /// The engine-profile document {"generator", "input" (when set), "convention", "profile",
    /// "data"} of a JSON profile (shProfileIsJson), its data from shProfileData(profile,
    /// *radiance, frame), and "sun" when the document has one.
    /// Errors: those of shProfileData; InvalidArgument when there is no radiance.
    Result<nlohmann::ordered_json> toProfileJson(ShProfile profile, UnityFrame frame) const;

    /// Reads a document. Every member it knows is checked where present: "radiance" and
    /// "irradiance" hold (order+1)^2 [r, g, b] number triples (order <= kMaxShOrder; the same count
    /// when both are there, and convention.order agrees), "matrices" three 4x4 number arrays,
    /// "convention", "input" and "stats" the types of docs/shproject.md#json-output; unknown members
    /// are ignored; "sun" is null or an object whose to_sun is a unit vector, illuminance three
    /// non-negative numbers and angular_radius_deg a number in [0, 45]. No member is required.
    /// Errors (hint ErrorHint::ShDocument, no path set; messages name the JSON path):
    /// InputInvalid (malformed JSON, NaN/Infinity tokens, a wrongly typed or sized member, null
    /// where a number belongs), NonFinite (numbers that overflow to Inf).
    static Result<ShDocument> parse(std::string_view text);
};

}  // namespace probe
