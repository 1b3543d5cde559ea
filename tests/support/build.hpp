#pragma once
// What kind of build the tests run in.

namespace vibrobed::test {

/// Whether the tests are built with AddressSanitizer and UndefinedBehaviorSanitizer (the
/// CMake preset asan-ubsan, scripts/sanitize.sh), where the code runs 5-10 times slower.
/// A long randomised test may then take a smaller instance of the same check (fewer steps
/// or a shorter run); what it checks is unchanged, and the ordinary build runs it in full.
#ifdef VIBROBED_SANITIZED_BUILD
inline constexpr bool kSanitizedBuild = true;
#else
inline constexpr bool kSanitizedBuild = false;
#endif

} // namespace vibrobed::test
