// The translation unit that builds the tests' shared precompiled header (VIBROBED_TEST_PCH,
// tests/CMakeLists.txt); it has no code of its own.
