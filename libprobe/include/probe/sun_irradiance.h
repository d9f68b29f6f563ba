// SPDX-License-Identifier: Apache-2.0
// Irradiance maps with the sun as a disc (docs/sun.md#irradiance-of-the-disc): the SH map of the
// residual plus the exact cosine-weighted integral of the sun's uniform disc at every texel.
#pragma once

#include <probe/error.h>
#include <probe/irradiance.h>
#include <probe/parallel.h>
#include <probe/sun.h>

namespace probe {

/// Adds sunIrradiance(sun, n) (divided by pi for EOverPi) to every texel of `map` with solid angle
/// > 0, n the texel's direction. Errors: InvalidArgument (the map's layout is invalid or its pixel
/// count does not match it).
Status addSunIrradiance(IrradianceMap& map, const Sun& sun, IrradianceNormalization norm = IrradianceNormalization::E,
                        const ExecOptions& exec = {});

}  // namespace probe
