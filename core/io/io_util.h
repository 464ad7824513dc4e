// Helpers shared by the mesh readers (core/io only; not a public header). Implemented in
// read_mesh.cpp.
#pragma once

#include <string>
#include <string_view>

namespace rectatlas::core::io {

// The whole file as bytes. Throws IoError "PATH: cannot open: <strerror>" when the path is
// missing, unreadable or a directory. Reads exactly the file's size: no unbounded growth.
std::string readFileBytes(const std::string& path);

// A token as it may appear inside a one-line message: at most maxChars characters, bytes outside
// printable ASCII shown as \xNN, and "..." when cut. Keeps messages one line whatever the input.
std::string printableToken(std::string_view token, size_t maxChars = 24);

// "0x0a" style rendering of one byte, for "unexpected byte" messages.
std::string hexByte(unsigned char byte);

}  // namespace rectatlas::core::io
