// SPDX-License-Identifier: Apache-2.0
// SH + sun irradiance maps (docs/sun.md#irradiance-of-the-disc).
#include <probe/sun_irradiance.h>

#include <vector>

namespace probe {

Status addSunIrradiance(IrradianceMap& map, const Sun& sun, IrradianceNormalization norm, const ExecOptions& exec) {
    if (Status st = validateLayout(map.layout); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(map.layout, dirs, omega);
    if (map.rgb.size() != 3 * dirs.size())
        return makeError(ErrorCode::InvalidArgument, "the irradiance map's pixels do not match its layout");
    const double scale = norm == IrradianceNormalization::EOverPi ? 1.0 / 3.14159265358979323846 : 1.0;
    parallelFor(exec, (long long)dirs.size(), [&](long long k) {
        if (omega[size_t(k)] <= 0.0) return;
        const glm::dvec3 e = sunIrradiance(sun, dirs[size_t(k)]) * scale;
        for (int c = 0; c < 3; ++c) map.rgb[size_t(3 * k + c)] = float(double(map.rgb[size_t(3 * k + c)]) + e[c]);
    });
    return {};
}

}  // namespace probe
