// SPDX-License-Identifier: Apache-2.0
// probediff's reports: the JSON document of --json and the one-line summary
// (docs/probediff.md#output).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <probe/diff.h>

namespace probe::diff_tool {

nlohmann::ordered_json shJson(const ShDiff& d);
nlohmann::ordered_json envJson(const EnvDiff& d, double percentile);
nlohmann::ordered_json shadowJson(const ShadowDiff& d);
nlohmann::ordered_json cubeJson(const CubeDiff& d, double percentile);

/// The metrics a person reads first, as one phrase (no verdict).
std::string shSummary(const ShDiff& d);
std::string envSummary(const EnvDiff& d, double percentile);
std::string shadowSummary(const ShadowDiff& d);
std::string cubeSummary(const CubeDiff& d, double percentile);

/// "field a vs b" for the first mismatches (the one-line exit-2 message).
std::string mismatchText(const std::vector<ConventionMismatch>& m);

}  // namespace probe::diff_tool
