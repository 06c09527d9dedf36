#pragma once
// Reading TOML text that a user or a data file supplies, with its bytes checked first.
//
// TOML documents must be valid UTF-8 (TOML v1.0.0, "Spec"). Debian 12's toml11 3.7 does not check
// this itself, and its literal-string parser reads past the end of its buffer on some invalid
// sequences (found by fuzz_case in session 15: a quote, 170 bytes 0xff, a quote). Every reader of
// a TOML file in gransol goes through these functions, so such a file is refused with its file,
// line and column before toml11 sees it.
#include <toml.hpp>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace gransol::materials {

// Not valid UTF-8, or a file that cannot be read. The message starts "file:line:col:" or "file:".
struct TomlTextError : std::runtime_error { using std::runtime_error::runtime_error; };

// Offset of the first byte of the first invalid UTF-8 sequence in `text`, or npos when it is all
// valid. Invalid: stray continuation bytes, truncated sequences, overlong forms (C0, C1 leads and
// short 3- and 4-byte forms), UTF-16 surrogates (U+D800-DFFF), code points past U+10FFFF.
std::size_t first_invalid_utf8(const std::string& text);

// Throws TomlTextError "name:line:col: not valid UTF-8 ..." when `text` is not UTF-8.
void require_utf8(const std::string& text, const std::string& name);

// Reads `path` whole, checks it is UTF-8, and parses it. Errors from toml11 (syntax) are passed on
// as toml11 throws them (std::exception); unreadable or non-UTF-8 files throw TomlTextError.
toml::value parse_toml_file(const std::string& path);

}  // namespace gransol::materials
