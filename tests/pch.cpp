// An empty test program: it owns the precompiled header that every test program reuses
// (tests/CMakeLists.txt), built with the same flags as they are.
