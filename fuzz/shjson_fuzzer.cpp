// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over probe::ShDocument::parse, the reader of shproject's JSON document that
// irradiance --sh, probeview and probediff use (docs/shproject.md#json-output). Any bytes must give coefficients or an
// Error, never an exception, a crash or an unbounded allocation; accepted coefficients are finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include <probe/sh.h>
#include <probe/sh_document.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    probe::Result<probe::ShDocument> r = probe::ShDocument::parse(text);
    if (r && r->radiance) {
        const probe::ShCoeffs& c = *r->radiance;
        if (c.order < 0 || c.order > probe::kMaxShOrder || c.rgb.size() != size_t(probe::shCoeffCount(c.order)))
            std::abort();
        for (const auto& v : c.rgb)
            if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) std::abort();
    }
    return 0;
}
