#pragma once
/// @file
/// vita's version, as macros and as a constexpr string.

#define VITA_VERSION_MAJOR 0
#define VITA_VERSION_MINOR 1
#define VITA_VERSION_PATCH 0

namespace vita {
/// The library version, "major.minor.patch".
inline constexpr const char* version_string = "0.1.0";
}  // namespace vita
