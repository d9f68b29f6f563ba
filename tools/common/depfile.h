// SPDX-License-Identifier: Apache-2.0
// Make-syntax depfiles that GNU make (`-include`) and Ninja (`deps = gcc`) read the same way
// (docs/shadowbake.md#depfiles).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace probe::cli {

/// `path` escaped for a depfile: space -> `\ `, `$` -> `$$`, `#` -> `\#`, `:` -> `\:`; every other
/// byte written as it is. std::nullopt when no spelling means the same file to both make and Ninja:
/// control characters (newline, tab, ...), one of `"'&;<>?*[]\^`|()=`, a leading `~`, a trailing
/// `:`, or (for a target) a `%`. `why` then says which character it was.
std::optional<std::string> depfileEscape(const std::string& path, bool target, std::string* why = nullptr);

/// `path` with control characters written as \n, \r, \t or \xNN, for a one-line message.
std::string printablePath(const std::string& path);

/// The depfile text `TARGET: DEP...\n`, or std::nullopt with `bad` naming the path that cannot be
/// written (and `why` the reason).
std::optional<std::string> depfileText(const std::string& target, const std::vector<std::string>& deps,
                                       std::string& bad, std::string& why);

}  // namespace probe::cli
