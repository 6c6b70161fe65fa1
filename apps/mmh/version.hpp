#pragma once

namespace mmh::app {

/// The project's version (CMake's project(VERSION)) and the commit it is built from (`git
/// rev-parse --short`, "-dirty" with uncommitted changes to tracked files, "unknown" outside a
/// checkout).
const char* version();
const char* commit();

}  // namespace mmh::app
