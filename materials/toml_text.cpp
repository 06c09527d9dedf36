#include "materials/toml_text.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace gransol::materials {

std::size_t first_invalid_utf8(const std::string& t) {
  const auto* u = reinterpret_cast<const unsigned char*>(t.data());
  const std::size_t n = t.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = u[i];
    std::size_t len;
    unsigned cp;
    if (c < 0x80) { ++i; continue; }
    if (c >= 0xC2 && c <= 0xDF) { len = 2; cp = c & 0x1F; }
    else if (c >= 0xE0 && c <= 0xEF) { len = 3; cp = c & 0x0F; }
    else if (c >= 0xF0 && c <= 0xF4) { len = 4; cp = c & 0x07; }
    else return i;  // a continuation byte, an overlong lead (C0, C1) or F5-FF
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      if ((u[i + k] & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (u[i + k] & 0x3F);
    }
    // overlong forms, UTF-16 surrogates, beyond U+10FFFF
    if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10FFFF)) || (cp >= 0xD800 && cp <= 0xDFFF))
      return i;
    i += len;
  }
  return std::string::npos;
}

void require_utf8(const std::string& text, const std::string& name) {
  const std::size_t bad = first_invalid_utf8(text);
  if (bad == std::string::npos) return;
  const std::size_t line = 1 + std::size_t(std::count(text.begin(), text.begin() + std::ptrdiff_t(bad), '\n'));
  const std::size_t bol = text.rfind('\n', bad == 0 ? 0 : bad - 1);
  const std::size_t col = 1 + bad - (bol == std::string::npos || bad == 0 ? 0 : bol + 1);
  throw TomlTextError(name + ":" + std::to_string(line) + ":" + std::to_string(col) +
                      ": not valid UTF-8 (a TOML file must be UTF-8 text)");
}

toml::value parse_toml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TomlTextError(path + ": cannot open the file for reading");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw TomlTextError(path + ": read error");
  const std::string text = buf.str();
  require_utf8(text, path);
  std::istringstream ss(text);
  return toml::parse(ss, path);
}

}  // namespace gransol::materials
